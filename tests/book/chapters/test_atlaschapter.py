"""The atlas chapter's numbers and sentences (sam.book.chapters.atlas) on a small sweep."""

import math

import numpy as np
import pytest

import chapterprose
from sam.analysis import sweeps
from sam.analysis.classify import within_radius
from sam.book.chapters import atlas as A


@pytest.fixture(scope="module")
def atlas():
    return A.run_atlas(1.5, 3.0, 0.25, theta0_deg=90.0, r0=1.0, g=9.8, t_max=10.0, dt=0.001, threshold=0.01)


class _Others(dict):
    """The values of the atlas's other paragraphs (glued by other cells, tested by other tests): a placeholder that
    takes their formats."""

    def __missing__(self, key):
        return math.nan


def _prose(values: dict) -> str:
    """The atlas page's Markdown with ``values`` pasted in (each of them pasted by the page)."""
    assert set(values) <= chapterprose.pasted("atlas", "atlas")
    return chapterprose.render("atlas", "atlas", _Others(values))


def test_the_sweep_is_sam_sweep_on_the_exact_grid(atlas):
    assert [r.mu for r in atlas.rows] == [1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0]
    assert atlas.rows == sweeps.sweep([1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0], **atlas.run, robustness=True)
    v = A.sweep_values(atlas, 90.0)
    assert v["n"] == 7 and v["paper_n"] == 9501 and v["theta0"] == 90.0
    assert v["paper_estimate"] == pytest.approx(atlas.seconds / 7 * 9501)


def test_outcome_table_counts_every_run(atlas):
    table = A.outcome_table(atlas)
    rows = table.splitlines()[2:]
    assert sum(int(r.split("|")[2]) for r in rows) == 7
    assert [r.split("|")[1].strip() for r in rows] == ["completed", "singular", "overflow"]


def test_radius_findings_use_the_ledger_criterion(atlas):
    cols = atlas.cols
    bounded = (cols["status"] == "completed") & np.isfinite(cols["energy_bound"])
    over = int(np.sum(bounded & ~within_radius(cols["r_max"], 1.0)))
    values = A.radius_values(atlas, 90.0)
    text = _prose(values)
    assert f"runs are completed and bounded ($\\mu > 1$); **{over}** of them" in text
    assert "($r_{\\max} > r_0 (1 + 1e-09)$, the same criterion as the [claims ledger](ledger.ipynb)'s claim" in text
    assert "- The farthest reaches $r$ = " in text and f"- {values['radius_figures']} - Verdict on this sweep" in text
    figures = ("Of the ", "No catalogue figure is released this way.")
    assert values["radius_figures"].startswith(figures[0] if atlas.marks else figures[1])
    assert ("the sentence **does not hold" in text) == (over > 0)
    verdict = "holds over the whole sweep" if over == 0 else "does not hold as a statement about bounded orbits"
    assert f"the sentence **{verdict}** from rest at 90°; the bound that holds for every run is the" in text
    b = A.bound_values(atlas)
    assert b["bound_ok"] == b["bound_n"] and b["bound_ratio"] <= 1.0


def test_montage_is_checked_against_the_sweep(atlas):
    mus, trajs = A.montage(atlas, 2.0, 3)
    assert list(mus) == [2.0, 2.25, 2.5] and [t.mu for t in trajs] == [2.0, 2.25, 2.5]
    broken = A.Atlas(**{**atlas.__dict__, "rows": list(reversed(atlas.rows))})
    with pytest.raises(AssertionError, match="do not summarise"):
        A.montage(broken, 2.0, 3)


def test_marks_table_without_marks_says_so(atlas):
    empty = A.Atlas(**{**atlas.__dict__, "marks": []})
    assert A.marks_table(empty).startswith("No catalogue figure")


@pytest.mark.parametrize(
    "start, count, name",
    [
        (5.0, 3, "montage_start"),
        (2.75, 3, "montage_start"),
        (float("nan"), 2, "montage_start"),
        (2.0, 0, "montage_count"),
        (2.0, -2, "montage_count"),
        (2.0, 1.5, "montage_count"),
    ],
)
def test_montage_refuses_what_the_grid_cannot_give(atlas, start, count, name):
    with pytest.raises(ValueError, match=name):
        A.montage(atlas, start, count)


def test_run_atlas_names_a_bad_angle():
    with pytest.raises(ValueError, match="theta0_deg"):
        A.run_atlas(1.5, 2.0, 0.25, theta0_deg="x", r0=1.0, g=9.8, t_max=1.0, dt=0.001, threshold=0.01)


def test_the_robustness_of_the_atlas(atlas):
    """Every image judged; the counts add up, the sentences name the tolerances and the stretches."""
    from sam.analysis import robustness as R

    v = A.robustness_values(atlas)
    assert v["rob_n"] == 7 == v["rob_robust"] + v["rob_artefact"] + v["rob_undecidable"]
    assert v["rob_to_singular"] + v["rob_to_nonsingular"] == v["rob_artefact"]
    assert v["rob_robust_pct"] + v["rob_artefact_pct"] + v["rob_undecidable_pct"] == pytest.approx(100.0)
    text = _prose(A.robustness_ranges(atlas))
    rtols = " and ".join(f"{x:g}" for x in R.SWEEP_RTOLS)
    assert f"the compiled DOP853 at rtol = atol = {rtols}, each with" in text and "within 1% of the threshold" in text
    n = len(A._ranges(atlas, R.ARTEFACT))
    assert f"at {n} {'stretch' if n == 1 else 'stretches'} of the grid: " in text and ("grid: none." in text) == (
        n == 0
    )
    note = A.undecidable_note(atlas)
    assert (note is None) == (len(A._ranges(atlas, R.UNDECIDABLE)) == 0)
    assert A.artefact_ranges([1.0, 1.1, 1.2, 1.5], [True, True, False, True], 0.1) == [(1.0, 1.1, 2), (1.5, 1.5, 1)]
    fig = A.robustness_figure(atlas)
    assert len(fig.axes) == 2


@pytest.mark.parametrize("draw", ["atlas_figure", "robustness_figure", "thumbnail_figure"])
def test_the_atlas_figures_are_legible_on_a_phone(atlas, draw):
    """Each atlas figure, shown at a phone's column width, draws no text under ``LEGIBLE_PX`` (review 9: the
    thumbnails' titles were 5 px)."""
    import matplotlib.pyplot as plt

    from figlegibility import LEGIBLE_PX, small_texts

    if draw == "thumbnail_figure":
        import sam

        fig = A.thumbnail_figure([sam.simulate(mu, theta0=1.0, t_max=2.0) for mu in (1.5, 2.0, 3.0, 5.0)])
    elif draw == "atlas_figure":
        fig = A.atlas_figure(atlas.rows, atlas.marks, r0=1.0)
    else:
        fig = A.robustness_figure(atlas)
    try:
        assert not small_texts(fig), f"texts under {LEGIBLE_PX} px on a phone: {small_texts(fig)[:6]}"
    finally:
        plt.close(fig)


def test_the_mirror_image_launches_are_marked_with_the_sweep_they_equal(atlas):
    """Review 10: the atlas from +90° counted 2 + 6 catalogue figures and silently left out those launched from −90°
    (μ = 1.173, 1.555, ...), whose r(t) is the same bit for bit; the periodic-orbits page counts them."""
    import math

    import sam
    from sam.book.catalogue import load_catalogue

    run = dict(theta0=math.pi / 2, r0=1.0, rdot0=0.0, thetadot0=0.0, g=9.8, t_max=80.0, dt=0.001, threshold=0.01)
    entries = load_catalogue()
    marks = A.catalogue_marks(entries, mu_min=1.0, mu_max=3.0, **run)
    ids = {e.id for e, _ in marks}
    mirrored = [e for e in entries if e.id in ids and e.theta0 == -90.0]
    assert mirrored and {"wiki-mu1.173", "wiki-mu1.555"} <= {e.id for e in mirrored}
    for e, row in marks:
        if e.theta0 == -90.0:  # the mirror image's run summarises to the +90° run's row
            plus = sam.simulate(e.mu, **run)
            assert (row.status, row.t_end, row.r_min, row.r_max) == (
                plus.status,
                plus.t_end,
                plus.r.min(),
                plus.r.max(),
            )
    assert not any(e.theta0 not in (90.0, -90.0) for e, _ in marks)
    values = A.radius_values(atlas, 90.0)
    assert (
        " completed catalogue figures released this way or in mirror image" in values["radius_figures"]
        or not atlas.marks
    )
