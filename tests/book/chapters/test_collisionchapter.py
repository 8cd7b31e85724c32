"""The mu = 3 chapter's numbers, tables and sentences (sam.book.chapters.collisions), with small parameters."""

import ast
import dataclasses
import inspect
import json
import math
from pathlib import Path

import pytest

import chapterprose
from sam.analysis.collision import LIMITS_FILE, collision_limit, collision_return, first_order_return_time, read_limits
from sam.book.chapters import collisions as C
from sam.book.chapters.collisions import COLLISION_ANGLES

NOTEBOOK = Path(__file__).resolve().parents[3] / "notebooks" / "collisions.ipynb"
#: Small parameters: two speeds (one the catalogue launch's 3 m/s), three mass ratios, the shortest limit sequence
#: at the loosest tolerance collision_limit allows.
SMALL = dict(
    speeds=[2.0, 3.0],
    drift_mu_min=1.5,
    drift_mu_max=6.0,
    drift_n=3,
    window=1.0,
    limit_halvings=3,
    limit_rtol=1e-6,
    near_vertical=179.9,
    fixed_thetadot=2.0,
)


@pytest.fixture(scope="module")
def ch():
    return C.compute(**SMALL)


def _parameters_cell():
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    cell = next(c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", []))
    tree = ast.parse("".join(cell["source"]))
    return {n.target.id: ast.literal_eval(n.value) for n in tree.body if isinstance(n, ast.AnnAssign)}


#: Parameters the book build gives every template that takes them (the manifest's ``parameters``), not the chapter's.
BUILD_PARAMETERS = ("outdir", "catalogue")


def test_compute_takes_exactly_the_notebooks_papermill_parameters():
    cell = _parameters_cell()
    params = [n for n in cell if n not in BUILD_PARAMETERS]  # the build's own: where to write and read
    takes = list(inspect.signature(C.compute).parameters)
    assert [n for n in takes if n not in BUILD_PARAMETERS] == params
    assert set(takes) - set(params) <= set(cell)  # a build parameter it takes (outdir: the stored runs) is the page's
    assert set(SMALL) == set(params)


def test_the_notebook_calls_the_module_and_keeps_no_logic():
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    code = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    assert any("C.compute(" in s for s in code) and any("C.write_ledger_limits(" in s for s in code)
    assert not any("def " in s or 'f"' in s for s in code)
    assert max(len(s.splitlines()) for s in code) <= 17  # the first cell's imports and the shared parameter check


def test_the_survey_has_one_launch_per_angle_and_speed(ch):
    assert list(ch.table) == list(ch.limits) == SMALL["speeds"]
    for v in SMALL["speeds"]:
        assert [round(math.degrees(c.launch_angle), 9) for c in ch.table[v]] == list(COLLISION_ANGLES)
        assert [c.speed for c in ch.limits[v]] == [v] * len(COLLISION_ANGLES)
    assert len(ch.drifts) == len(ch.fixed) == SMALL["drift_n"]
    assert [d.mu for d in ch.drifts] == [1.5, 3.75, 6.0]


@pytest.mark.parametrize("table", [C.limits_table, C.returns_table])
def test_the_tables_have_one_row_per_launch_angle_and_speed(ch, table):
    lines = table(ch).splitlines()
    rows = lines[2:]
    assert len(rows) == len(COLLISION_ANGLES) * len(SMALL["speeds"])
    assert lines[1] == "|" + "---|" * (lines[0].count("|") - 1)
    cells = [[x.strip() for x in r.split("|")[1:-1]] for r in rows]
    assert [(c[0], c[1]) for c in cells] == [(f"{a:g}", f"{v:g}") for v in SMALL["speeds"] for a in COLLISION_ANGLES]


def test_a_limit_is_the_direct_call_and_the_table_prints_it(ch):
    k = COLLISION_ANGLES.index(30.0)
    direct = collision_limit(math.radians(30.0), speed=3.0, **ch.lim_kw)
    assert ch.limits[3.0][k] == direct
    row = C.limits_table(ch).splitlines()[2 + len(COLLISION_ANGLES) + k]
    assert row.startswith(f"| 30 | 3 | {direct.tg_over_v[0]:.5f} | {direct.tg_over_v_limit:.7f} |")


def test_a_return_is_the_direct_call_with_its_first_order_time(ch):
    c = ch.table[2.0][0]
    direct = collision_return(
        math.radians(COLLISION_ANGLES[0]),
        speed=2.0,
        eps=ch.tear.r0,
        dt=ch.tear.dt,
        threshold=ch.tear.threshold,
        g=ch.tear.g,
    )
    assert (c.return_time, c.return_angle, c.returned) == (direct.return_time, direct.return_angle, direct.returned)
    fo = first_order_return_time(
        c.launch_angle,
        speed=2.0,
        eps=ch.tear.r0,
        threshold=ch.tear.threshold,
        mu=3.0,
        g=ch.tear.g,
        matched_energy=False,
    )
    assert C.first_order(ch, c) == fo
    assert C.returns_table(ch).splitlines()[2].endswith(f"| {fo:.4f} |")


def test_the_sequence_table_has_a_row_per_launch_and_dashes_the_undefined_values(ch):
    c = ch.limits_shapes[0]
    lines = C.sequence_table(c).splitlines()
    assert len(lines) == 2 + len(c.eps) + 1
    assert "nan" not in C.sequence_table(c)
    assert lines[2].startswith(f"| {c.eps[0]:.4g} | {c.launch_speeds[0]:.6f} | {c.tg_over_v[0]:.7f} | \u2014 |")
    assert "| |" not in C.sequence_table(c)
    assert lines[-1].startswith(f"| $\\to 0$ (Richardson) | {c.speed:g} | **{c.tg_over_v_limit:.7f}**")
    assert C.sequence_heading(ch.tear, c).startswith(
        f"**[{ch.tear.title}](pivot-mu3-teardrop.ipynb)** ($v$ = 3 m/s, {SMALL['limit_halvings'] + 1} launches"
    )


def test_the_paragraphs_print_the_computed_numbers(ch):
    values = C.prose_values(ch)
    # the page's paragraphs paste exactly the values the module computes
    assert chapterprose.pasted("collisions", "collisions") == set(values)
    text = chapterprose.render("collisions", "collisions", values)
    assert f"at most {ch.rel3:.1e} of its largest value" in text
    assert f"for 3 mass ratios from 1.5 to 6: the two agree to {ch.worst:.1e}" in text
    assert f"closed form to {ch.worst_fixed:.1e}" in text
    assert "$\\dot\\theta$ = 2 rad/s" in text
    assert f"speed {ch.tear.rdot0:g} m/s, step {ch.tear.dt:g} s" in text
    c = ch.limits_shapes[0]
    assert f"measured at the smallest $\\varepsilon$: {c.time_slope:.4f}" in text
    assert "speeds 2, 3 m/s" in text and f"extrapolated $Tg/v$ = {ch.limit_vertical.tg_over_v_limit:.7f}" in text
    assert f"at 179.9° the launch from $\\varepsilon$ = {ch.limit_near.eps[0]:g} m" in text
    n = len(COLLISION_ANGLES) * len(SMALL["speeds"])
    assert f"({sum(c.returned for rs in ch.table.values() for c in rs)} of {n})" in text
    assert "from 2 to 3 m/s" in text and f"= {(3 / 2) ** 2:.2f} for" in text
    assert f"from {ch.peaks[0].tension_peak:.3g} N/kg at $\\varepsilon$ = {ch.eps_list[0]:g} m" in text


def test_the_ledgers_limits_are_written_only_with_the_catalogue_speed(ch, tmp_path):
    path = C.write_ledger_limits(ch, tmp_path)
    assert path == tmp_path / LIMITS_FILE
    back = read_limits(path, dict(speed=ch.tear.rdot0, **ch.lim_kw), COLLISION_ANGLES)

    def as_json(limits):  # NaN (an order not defined) is not equal to itself: compare the stored text
        return {a: json.dumps(L.as_dict()) for a, L in limits.items()}

    assert as_json(back) == as_json(dict(zip(COLLISION_ANGLES, ch.limits[ch.tear.rdot0], strict=True)))
    other = dataclasses.replace(ch, limits={2.0: ch.limits[2.0]})
    assert C.write_ledger_limits(other, tmp_path / "none") is None
    assert not (tmp_path / "none").exists()


@pytest.mark.parametrize(
    "name, bad",
    [
        ("speeds", []),
        ("speeds", [2.0, -1.0]),
        ("speeds", "2.0"),
        ("drift_mu_min", math.nan),
        ("drift_mu_min", 7.0),
        ("drift_n", 1),
        ("drift_n", 2.5),
        ("window", 0.0),
        ("window", 30.0),
        ("limit_halvings", 2),
        ("limit_rtol", 0.0),
        ("near_vertical", 200.0),
        ("near_vertical", "x"),
        ("fixed_thetadot", math.inf),
    ],
)
def test_a_bad_parameter_is_named(name, bad):
    with pytest.raises(ValueError, match=name):
        C.compute(**{**SMALL, name: bad})
