"""Outcomes beyond the predictability horizon are not facts (issue 11, item 7)."""
import math

import pytest

from sam.analysis.decidable import AGREEMENT_FRACTION, outcome_scan

PAPER = dict(theta0=math.radians(-90.0), t_max=80.0)  # the paper's own figures: from rest at -90 deg, 80 s


def _rule_holds(s):
    # the rule, restated: same outcome at every tolerance and decided before the horizon of the best pair
    same = len(set(s.statuses)) == 1
    assert s.same_outcome == same
    assert s.horizon == s.pair_horizons[-1]
    assert s.decided_at == max(s.t_ends)
    assert s.decidable == (same and s.decided_at < s.horizon)
    assert (s.outcome == s.statuses[0]) if s.decidable else (s.outcome is None)
    assert ("a fact at this precision" in s.statement) == s.decidable
    assert ("not decidable at this precision" in s.statement) == (not s.decidable)


@pytest.mark.slow  # make test only: seconds of its own (issue 23, the fast tier)
def test_regular_orbit_is_decidable_and_completes():
    s = outcome_scan(2.394, theta0=math.radians(90.0), t_max=80.0)
    _rule_holds(s)
    assert s.statuses == ("completed",) * 4
    assert s.decidable and s.outcome == "completed"
    assert s.horizon == math.inf and s.pair_max_distance[-1] < 1e-6
    rows = s.rows()
    assert [r[0] for r in rows] == list(s.rtols) and math.isnan(rows[-1][5])


def test_fast_singular_orbit_is_decidable():
    s = outcome_scan(10.0, **PAPER)
    _rule_holds(s)
    assert s.decidable and s.outcome == "singular"
    assert max(s.t_ends) - min(s.t_ends) < 1e-6 and s.t_ends[0] < 2.0


@pytest.mark.slow  # make test only: seconds of its own (issue 23, the fast tier)
def test_paper_mu8_6_is_past_its_horizon():
    s = outcome_scan(8.6, **PAPER)
    _rule_holds(s)
    # chaotic: the two most accurate runs part well before the 80 s the question is about
    assert s.horizon < 80.0
    # looser tolerances part earlier: the horizon is a property of the precision, not of the orbit
    assert s.pair_horizons[0] < s.pair_horizons[-1]
    assert not s.decidable
    if len(set(s.statuses)) > 1:
        assert not s.same_outcome and "not decidable" in s.statement


def test_same_outcome_after_the_horizon_is_still_not_decidable():
    # with an agreement amount far below the integration error, the best runs "part" before the event
    s = outcome_scan(8.3, **PAPER, agreement_tol=1e-12)
    _rule_holds(s)
    assert s.horizon < s.decided_at
    assert not s.decidable
    if s.same_outcome:
        assert "same outcome" in s.statement


def test_scan_is_reproducible_and_defaults_to_one_percent_of_the_threshold():
    a, b = outcome_scan(10.0, **PAPER), outcome_scan(10.0, **PAPER)
    assert a == b and a.as_dict() == b.as_dict()
    assert a.agreement_tol == pytest.approx(AGREEMENT_FRACTION * 0.01 * 1.0)
    c = outcome_scan(10.0, **PAPER, r0=2.0, threshold=0.02)
    assert c.agreement_tol == pytest.approx(AGREEMENT_FRACTION * 0.02 * 2.0)


@pytest.mark.parametrize("kw, name", [
    (dict(rtols=(1e-12,)), "rtols"),
    (dict(rtols=(1e-12, 1e-11)), "rtols"),
    (dict(rtols=(1e-10, 0.0)), "rtols"),
    (dict(rtols=(1e-13, 1e-15)), "rtols"),
    (dict(rtols="abc"), "rtols"),
    (dict(atol=2.0), "atol"),
    (dict(agreement_tol=-1.0), "agreement_tol"),
    (dict(threshold=0.0), "agreement_tol"),
    (dict(t_max=-1.0), "t_max"),
])
def test_bad_input_is_rejected(kw, name):
    with pytest.raises(ValueError, match=name):
        outcome_scan(10.0, **{**PAPER, **kw})


def test_bad_mass_ratio_is_rejected():
    with pytest.raises(ValueError, match="mu"):
        outcome_scan(-1.0, **PAPER)
