"""The integrable case mu = 3: Tufillaro's invariant, collision orbits, the tension peak."""
import math

import pytest

from sam.collision import collision_peak, collision_return, invariant_drift

LAUNCH = dict(speed=3.0, eps=0.01, dt=1e-4, threshold=0.5)


def test_invariant_is_conserved_at_mu3_and_drifts_by_the_closed_form_elsewhere():
    d3 = invariant_drift(3.0, theta0=math.pi / 2)
    assert d3.max_relative_change < 1e-7 and d3.closed_form_rate == 0.0
    for mu in (2.0, 4.5):
        d = invariant_drift(mu, theta0=math.pi / 2)
        assert d.max_relative_change > 0.1
        assert d.measured_rate == pytest.approx(d.closed_form_rate, rel=1e-5)
    # the sign of the drift follows mu - 3
    assert invariant_drift(2.0, theta0=math.pi / 2).measured_rate < 0 < invariant_drift(4.5, theta0=math.pi / 2).measured_rate


@pytest.mark.parametrize("angle", [20.0, 75.0, 140.0])
def test_collision_orbit_returns_symmetrically(angle):
    c = collision_return(math.radians(angle), **LAUNCH)
    assert c.returned
    assert abs(c.asymmetry) < math.radians(2.0)
    half = collision_return(math.radians(angle), **{**LAUNCH, "eps": 0.005})
    assert abs(half.asymmetry) == pytest.approx(abs(c.asymmetry) / 2, rel=0.2)  # -> 0 with eps
    assert c.return_time * 9.8 / 3.0 == pytest.approx(4.0, rel=0.02)


def test_collision_return_off_mu3_is_not_symmetric():
    c = collision_return(math.radians(45.0), mu=2.0, **LAUNCH)
    assert (not c.returned) or abs(c.asymmetry) > math.radians(5.0)


def test_tension_peak_grows_as_the_launch_radius_shrinks():
    a = collision_peak(math.radians(30.0), speed=3.0, eps=0.02)
    b = collision_peak(math.radians(30.0), speed=3.0, eps=0.01)
    assert b.tension_peak > 3 * a.tension_peak
    assert b.r_min < a.r_min < 0.02


def test_bad_speed_is_rejected():
    with pytest.raises(ValueError, match="speed"):
        collision_return(0.5, speed=-1.0, eps=0.01, dt=1e-4, threshold=0.5)


def test_instantaneous_rate_at_a_fixed_state_is_proportional_to_mu_minus_3():
    from sam.collision import invariant_rate_at

    state = (1.0, 0.3, 1.2, 2.0)
    slopes = []
    for mu in (1.5, 2.5, 3.0, 4.0, 8.0):
        measured, closed = invariant_rate_at(state, mu)
        assert measured == pytest.approx(closed, rel=1e-6, abs=1e-9)
        if mu != 3.0:
            slopes.append(4 * (mu + 1) * closed / (mu - 3))
        else:
            assert abs(measured) < 1e-9
    assert max(slopes) == pytest.approx(min(slopes), rel=1e-12)
