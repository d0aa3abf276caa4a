"""The mission's progress line (quad_control.evaluation.progress): pairing by stamp, the errors, the period, rtf."""
import math

import numpy as np
import pytest

from quad_control.evaluation.progress import ProgressTracker


def rows(t, x):
    t = np.asarray(t, dtype=float)
    return np.column_stack([t, np.broadcast_to(x, t.shape), np.zeros_like(t), np.zeros_like(t)])


def test_desired_points_pair_with_the_odometry_of_their_stamp_even_when_late():
    tracker = ProgressTracker()
    stamps = np.arange(1, 101) * 1e-3
    tracker.add(rows(stamps[:50], 0.0), rows(stamps[:60], 0.01))  # 10 desired points ahead of their odometry
    assert tracker.error == pytest.approx(0.01) and tracker.max_error == pytest.approx(0.01)
    tracker.add(rows(stamps[50:], 0.0), rows(stamps[60:], 0.0))
    assert tracker.error == 0.0 and tracker.max_error == pytest.approx(0.01)
    assert len(tracker._pending) == 0  # every desired point found its odometry


def test_the_line_is_due_every_period_with_the_achieved_rtf():
    tracker = ProgressTracker(asked_rtf=1.0, period=10.0)
    assert tracker.due(0.0, 100.0, 'waiting') is None  # starts the count
    assert tracker.due(9.99, 109.0, 'tracking') is None
    line = tracker.due(10.04, 112.5, 'tracking')
    assert line.t == 10.04 and line.rtf == pytest.approx(10.04 / 12.5) and line.slow
    assert line.text() == 't=10.0s phase=tracking error=- (max -) rtf=0.80'
    assert 'below 90% of the asked 1' in line.warning()
    # The next line is due at 20 s (a whole period after the first was due), held at real time: not slow.
    assert tracker.due(19.99, 122.0, 'tracking') is None
    line = tracker.due(20.0, 122.46, 'hovering')
    assert line.rtf == pytest.approx(9.96 / 9.96) and not line.slow


def test_as_fast_as_possible_is_never_slow_and_errors_print_in_cm():
    tracker = ProgressTracker(asked_rtf=0.0, period=1.0)
    tracker.add(rows([0.001, 0.002], 0.0), rows([0.001, 0.002], [0.0245, 0.004]))
    tracker.due(0.0, 0.0, 'tracking')
    line = tracker.due(1.0, 100.0, 'tracking')
    assert not line.slow and line.text() == 't=1.0s phase=tracking error=0.4cm (max 2.5cm) rtf=0.01'


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match='rtf'):
        ProgressTracker(asked_rtf=-1.0)
    with pytest.raises(ValueError, match='period'):
        ProgressTracker(period=math.nan)
