"""The claims ledger: structure, computed verdicts, the numeric mechanics checks."""
import json
import math

import numpy as np
import pytest

import sam
from sam import ledger as L


def test_verdict_from_counts():
    assert L.verdict_from_counts(3, 3) == "reproduced"
    assert L.verdict_from_counts(0, 3) == "not reproduced"
    assert L.verdict_from_counts(1, 3) == "partly"
    with pytest.raises(ValueError, match="n_total"):
        L.verdict_from_counts(0, 0)


def test_claim_rejects_a_typed_or_invalid_verdict_and_non_numbers():
    with pytest.raises(ValueError, match="verdict"):
        L.Claim("x", "c", "s", "k", {"a": 1.0}, "true", "ledger")
    with pytest.raises(ValueError, match="number"):
        L.Claim("x", "c", "s", "k", {"a": "yes"}, "partly", "ledger")


def _states():
    traj = sam.simulate(2.0, theta0=math.pi / 2, t_max=5.0)
    return traj.state[:, ::250]


def _wrong_flow(r, rd, th, thd, mu, g):
    # a typo-sized error: the Coriolis term of theta'' with 1.9 instead of 2
    a = sam.model.accel(r, rd, th, thd, mu, g)
    return a[0], a[1], a[2], a[3] + 0.1 * rd * thd / r


def test_euler_lagrange_residual_small_for_sams_equations_and_large_for_a_wrong_lagrangian():
    res = L.euler_lagrange_residual(_states(), 2.0, 9.8)
    assert max(res) < 1e-7
    assert max(L.euler_lagrange_residual(_states(), 2.0, 9.8, flow=_wrong_flow)) > 1e-3


def test_hamilton_residual_small_and_sensitive():
    err = L.hamilton_residual(_states(), 2.0, 9.8)
    assert max(err.values()) < 1e-7
    assert max(L.hamilton_residual(_states(), 2.0, 9.8, flow=_wrong_flow).values()) > 1e-3


def test_wiki_claims_cover_the_physics_notes_items():
    assert sorted(L.WIKI_CLAIMS) == sorted(f"wiki-{i}" for i in range(1, 11))
    ids = [cid for cid, *_ in L.CLAIMS]
    assert len(ids) == len(set(ids))
    assert all(f"wiki-{i}" in ids for i in range(1, 11))


@pytest.fixture(scope="module")
def ledger():
    return L.build_ledger()


@pytest.mark.slow
def test_ledger_structure_and_json(ledger, tmp_path):
    path = L.write_ledger(ledger, tmp_path / "ledger.json")
    data = json.loads(path.read_text())
    assert [c["id"] for c in data["claims"]] == [cid for cid, *_ in L.CLAIMS]
    for c in data["claims"]:
        assert set(c) == {"id", "claim", "source", "check", "measured", "verdict", "evidence"}
        assert c["verdict"] in L.VERDICTS
        assert c["measured"] and all(v is None or isinstance(v, (int, float)) for v in c["measured"].values())
        assert c["check"] and c["evidence"]


@pytest.mark.slow
def test_ledger_known_outcomes(ledger):
    by = {c.id: c for c in ledger}
    # equations and Hamiltonian: numerically exact
    assert by["wiki-1"].verdict == by["wiki-2"].verdict == by["paper-equations"].verdict == "reproduced"
    # the paper's r <= 1 statement fails at mu = 1.173 (bound 1.173/0.173 ~ 6.8)
    rad = by["paper-radius"]
    assert rad.verdict != "reproduced" and rad.measured["largest_rmax_over_r0"] > 4
    assert rad.measured["energy_bound_of_largest"] == pytest.approx(1.173 / 0.173, rel=1e-9)
    # mu = 0.9 escapes
    assert by["paper-last-unbounded"].verdict == "reproduced"
    # for M > m no unbounded orbit exists: the motion-types claim can only be partly right
    assert by["wiki-4"].measured["n_unbounded"] == 0 and by["wiki-4"].verdict == "partly"
    # integrable case: no chaos at mu = 3
    assert by["wiki-10"].measured["n_chaotic_mu3"] == 0


def test_ledger_reads_the_survey_written_by_the_poincare_chapter(tmp_path):
    from sam.diagnostics import SURVEY

    rows = [{"mu": float(m), "n_orbits": 1, "n_chaotic": 0} for m in L.SECTION_MUS]
    survey = {"survey": dict(SURVEY), "sections": rows}
    assert L.load_survey(tmp_path) is None  # absent
    (tmp_path / L.SURVEY_FILE).write_text(json.dumps(survey))
    assert L.load_survey(tmp_path) == survey
    stale = {**survey, "survey": {**survey["survey"], "n_r": 99}}
    (tmp_path / L.SURVEY_FILE).write_text(json.dumps(stale))
    assert L.load_survey(tmp_path) is None
    other_mus = {**survey, "sections": rows[:-1]}
    (tmp_path / L.SURVEY_FILE).write_text(json.dumps(other_mus))
    assert L.load_survey(tmp_path) is None


@pytest.mark.build
def test_built_ledger_lists_every_claim_with_a_verdict():
    """The ledger the book build wrote (book/generated/ledger.json)."""
    import os

    path = L.LEDGER_PATH
    if not path.exists():
        if os.environ.get("SAM_REQUIRE_BUILD") == "1" or os.environ.get("CI"):
            pytest.fail(f"{path} missing: the build did not write the ledger")
        pytest.skip("the book is not built (book/generated/ledger.json missing): run `make book`")
    data = json.loads(path.read_text())
    assert [c["id"] for c in data["claims"]] == [cid for cid, *_ in L.CLAIMS]
    assert all(c["verdict"] in L.VERDICTS for c in data["claims"])
    # the verdicts follow from the numbers: rebuild each claim's verdict rule where it is a pure count
    by = {c["id"]: c for c in data["claims"]}
    m = by["paper-radius"]["measured"]
    assert by["paper-radius"]["verdict"] == L.verdict_from_counts(m["n_within_one"], m["n_bounded_figures"])
