"""The touchdown figure (quad_control.evaluation.plots.plot_touchdown): height and vertical speed, and the thrust
command as a third panel when given."""
import matplotlib.image as mpimg
import numpy as np

from quad_control.evaluation.plots import plot_touchdown


def _descent():
    """A hop: up 1 m in 0.5 s, hover, down at 0.3 m/s to the ground at t = 5.33 s, at rest (NED z = -height)."""
    t = np.arange(0.0, 8.0, 1e-3)
    height = np.where(t < 2.0, np.minimum(t / 0.5, 1.0), np.maximum(1.0 - 0.3 * (t - 2.0), 0.0))
    return t, np.column_stack([np.zeros_like(t), np.zeros_like(t), -height])


def test_the_thrust_is_a_third_panel_when_given(tmp_path):
    t, position = _descent()
    plot_touchdown(t, position, str(tmp_path / 'two.png'))
    thrust_t = t[::10]
    plot_touchdown(t, position, str(tmp_path / 'three.png'), thrust_t=thrust_t,
                   thrust=np.where(thrust_t < 5.4, 7.0, 0.0))
    two, three = mpimg.imread(str(tmp_path / 'two.png')), mpimg.imread(str(tmp_path / 'three.png'))
    assert two.shape[1] == three.shape[1]
    assert 1.3 < three.shape[0] / two.shape[0] < 1.7  # three rows of 2.4 in against two
