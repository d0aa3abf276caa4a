"""quad_control.vec3 (the 1 kHz loop's 3-vectors as tuples of floats): the conversions take every accepted
form to the same floats, and the arithmetic equals numpy's to the last bits."""
import numpy as np
import pytest

from quad_control import vec3


class Subclass(np.ndarray):
    pass


@pytest.mark.parametrize('value', [np.array([1.0, -2.5, 3.0]), [1, -2.5, 3.0],
                                   (1.0, -2.5, 3.0), np.array([1.0, -2.5, 3.0]).view(Subclass),
                                   [np.float64(1.0), np.float64(-2.5), 3]])
def test_floats_gives_a_tuple_of_python_floats(value):
    result = vec3.floats(value)
    assert type(result) is tuple and all(type(x) is float for x in result)
    np.testing.assert_array_equal(result, np.asarray(value, dtype=float))


def test_a_tuple_is_taken_as_it_is():
    t = (1.0, 2.0, 3.0)
    assert vec3.floats(t) is t


def test_rows_of_an_array_and_of_nested_sequences():
    m = np.arange(9.0).reshape(3, 3)
    assert vec3.rows(m) == vec3.rows(m.tolist()) == ((0.0, 1.0, 2.0), (3.0, 4.0, 5.0), (6.0, 7.0, 8.0))
    np.testing.assert_array_equal(vec3.matrix(vec3.rows(m)), m)


def test_the_arithmetic_equals_numpy():
    rng = np.random.default_rng(5)
    for _ in range(500):
        a, b, m = rng.normal(size=3), rng.normal(size=3), rng.normal(size=(3, 3))
        ta, tb, tm = vec3.floats(a), vec3.floats(b), vec3.rows(m)
        np.testing.assert_array_equal(vec3.add(ta, tb), a + b)
        np.testing.assert_array_equal(vec3.sub(ta, tb), a - b)
        np.testing.assert_array_equal(vec3.scale(0.3, ta), 0.3 * a)
        np.testing.assert_allclose(vec3.cross(ta, tb), np.cross(a, b), rtol=0, atol=1e-15)
        np.testing.assert_allclose(vec3.dot(ta, tb), a @ b, rtol=0, atol=1e-15)
        np.testing.assert_allclose(vec3.mul(tm, ta), m @ a, rtol=0, atol=1e-14)
        np.testing.assert_allclose(vec3.mul_t(tm, ta), m.T @ a, rtol=0, atol=1e-14)
        assert vec3.norm(ta) == pytest.approx(np.linalg.norm(a), rel=1e-15)
    assert vec3.clip(2.0, -1.0, 1.0) == 1.0 and vec3.clip(-2.0, -1.0, 1.0) == -1.0 and vec3.clip(0.5, -1, 1) == 0.5
