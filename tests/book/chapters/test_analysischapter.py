"""The analysis chapter's tables and sentences (sam.book.chapters.analysis): the same numbers as
sam.analysis.classify."""

import math

import pytest

import chapterprose
from sam.analysis import classify as C
from sam.book.chapters import analysis as A
from sam.book.chapters.periodic_orbits import PRINTED_ROUNDING
from sam.book.pages.report import fmt, markdown_table


@pytest.fixture(scope="module")
def ctx():
    return A.context()


def test_fmt_is_the_one_number_formatter():
    assert fmt(None) == fmt(math.nan) == fmt(math.inf) == "n/a"
    assert fmt(1.23456) == "1.235" and fmt(1.23456, ".2f") == "1.23" and fmt(3) == "3"


@pytest.mark.slow  # the context simulates and classifies every figure (tens of seconds)
def test_figures_table_has_one_row_per_figure_with_its_class(ctx):
    headers, rows = A.figures_table(ctx)
    assert len(rows) == len(ctx.entries) and all(len(r) == len(headers) for r in rows)
    for e, row in zip(ctx.entries, rows, strict=True):
        c = ctx.classes[e.id]
        assert row[0] == f"[{e.title}]({e.id}.ipynb)"  # by its title, never its id
        # a close return is "recurrent"; "periodic" is kept for exactly periodic orbits
        word = f"**{'recurrent' if c.motion == 'periodic' else c.motion}**"
        # a damped run says how much energy it loses (the damped figure); no other motion adds words
        assert row[-1].startswith(word) and (row[-1] != word) == (c.motion == "damped"), row[-1]
        if c.motion == "damped":
            assert f"{100 * C.energy_loss(ctx.trajs[e.id]):.0f}% of its energy" in row[-1]
        assert "periodic" not in row[-1] or "quasiperiodic" in row[-1]
        pivot = f"launched from the pivot ($r_0$ = {e.r0:g} m, threshold {e.threshold:g} $r_0$); "
        program = row[3].removeprefix(pivot)
        assert program.startswith("singular" if c.singular else "non-singular")
        verdict = ctx.studies[e.id]["verdict"]
        # the verdict once: in brackets after the orbit's answer, or alone when it is the answer ("not decidable")
        assert row[4].endswith(f"({verdict})") or row[4] == verdict, row[4]
        assert row[4].count(verdict) == 1, row[4]
        assert row[3].startswith("launched from the pivot") == e.id.startswith("pivot-")
    # the damped figure, and only it, loses energy by its equations
    damped = [e.id for e in ctx.entries if ctx.classes[e.id].motion == "damped"]
    assert damped and damped == [e.id for e in ctx.entries if e.model == "damped"]
    assert markdown_table(headers, rows).count("\n") == len(rows) + 1


@pytest.mark.slow  # the context simulates and classifies every figure (tens of seconds)
def test_summary_counts_add_up(ctx):
    s = _prose(ctx)
    n = len(ctx.entries)
    assert (
        f"Of the {n} figures, {sum(c.singular for c in ctx.classes.values())} are singular by the paper's program" in s
    )
    motions = ["recurrent" if c.motion == "periodic" else c.motion for c in ctx.classes.values()]
    for m in set(motions):
        assert f"{motions.count(m)} {m}" in s


def _values(ctx):
    return {**A.criteria_values(ctx, 200.0), **A.figures_values(ctx), **A.periodic_values(ctx)}


def _prose(ctx):
    """The page's prose with the values of ``ctx`` put in."""
    return chapterprose.render("analysis", "analysis", _values(ctx))


@pytest.mark.slow  # the context simulates and classifies every figure (tens of seconds)
def test_the_page_pastes_exactly_the_values_the_module_computes(ctx):
    values = [A.criteria_values(ctx, 200.0), A.figures_values(ctx), A.periodic_values(ctx)]
    assert sum(len(v) for v in values) == len(_values(ctx))  # no name glued twice
    assert chapterprose.pasted("analysis", "analysis") == set(_values(ctx))


@pytest.mark.slow  # the context simulates and classifies every figure (tens of seconds)
def test_criteria_state_the_constants(ctx):
    text = _prose(ctx)
    for value in (C.CHAOS_THRESHOLD, C.CHAOS_RATIO, C.LYAP_MIN_TIME, C.PERIODIC_TOL):
        assert f"{value:g}" in text
    assert "over 200 s" in text
    assert f"exceeds {C.CHAOS_THRESHOLD:g} s⁻¹ and is not decaying" in text
    assert f"$r_{{\\max}} > {C.UNBOUNDED_FACTOR:g}\\, r_0$ and" in text


@pytest.mark.slow  # the context simulates and classifies every figure (tens of seconds)
def test_periodic_summary_uses_the_printed_rounding(ctx):
    headers, rows = A.periodic_table(ctx)
    assert len(headers) == 10 and rows
    s = _prose(ctx)
    assert f"half a unit: {PRINTED_ROUNDING:g}" in s
    # wiki-mu2.394 lies within the rounding of mu* = 2.394327 (issue 11), wiki-mu21 does not
    inside = s.split("Within that rounding of an exactly periodic orbit: ")[1].split(". Outside it")[0]
    assert "wiki-mu2.394" in inside and "wiki-mu21" not in inside
