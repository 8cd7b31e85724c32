"""sam.book.pages.report: the numbers of a figure page, the template's parameters, provenance helpers."""

import json
import math

import numpy as np
import papermill
import pytest
import yaml

import sam
from sam.book.catalogue import CATALOGUE_PATH, REPO_ROOT, load_catalogue, load_groups
from sam.book.chapters import trajectory
from sam.book.pages import report
from sam.core.params import InitialState, RunConfig, SAMParams
from sam.core.trajectory import Trajectory

TEMPLATE = REPO_ROOT / "notebooks" / "trajectory.ipynb"


# -- agreement_time ------------------------------------------------------------
def test_identical_curves_agree_over_the_whole_span():
    t = np.arange(10) * 0.5
    a = np.sin(t)
    agr = trajectory.agreement_time(t, a, a.copy(), 1e-6)
    assert agr.time == 4.5 and agr.span == 4.5
    assert not agr.diverged and math.isnan(agr.first_exceed)
    assert agr.max_diff == 0.0


def test_first_exceedance_sets_the_agreement_time():
    t = np.arange(10) * 0.1
    a = np.zeros(10)
    b = np.zeros(10)
    b[6:] = 1e-3
    b[3] = 5e-7  # within tolerance: does not count
    agr = trajectory.agreement_time(t, a, b, 1e-6)
    assert agr.diverged
    assert agr.time == pytest.approx(0.5) and agr.first_exceed == pytest.approx(0.6)
    assert agr.max_diff == 5e-7


def test_nan_counts_as_disagreement_and_lengths_may_differ():
    t = np.arange(8) * 1.0
    a = np.zeros(8)
    b = np.zeros(5)
    b[2] = np.nan
    agr = trajectory.agreement_time(t, a, b, 1e-6)
    assert agr.diverged and agr.time == 1.0 and agr.span == 4.0
    agr = trajectory.agreement_time(t, a, np.zeros(5), 1e-6)
    assert not agr.diverged and agr.time == 4.0


def test_disagreement_at_the_first_point():
    agr = trajectory.agreement_time([0.0, 1.0], [0.0, 0.0], [1.0, 1.0], 1e-6)
    assert agr.diverged and agr.time == 0.0 and agr.first_exceed == 0.0


@pytest.mark.parametrize("tol", [0, -1, float("nan"), float("inf"), "x"])
def test_bad_tolerance_is_a_value_error(tol):
    with pytest.raises(ValueError, match="tol"):
        trajectory.agreement_time([0.0], [0.0], [0.0], tol)


def test_empty_curve_is_a_value_error():
    with pytest.raises(ValueError, match="common grid point"):
        trajectory.agreement_time([], [], [], 1e-6)


# -- trajectory_report ---------------------------------------------------------
KW = dict(theta0=math.radians(60.0), t_max=2.0)


def test_report_of_a_bounded_run():
    traj, ref = sam.simulate(3.0, **KW), sam.simulate_reference(3.0, **KW)
    rep = trajectory.trajectory_report(traj, ref)
    assert rep["status"] == traj.status == "completed"
    assert rep["message"] == traj.message
    assert rep["n_points"] == len(traj)
    assert rep["r_max"] == traj.r.max() and rep["r_min"] == traj.r.min()
    assert rep["energy_bounded"] and rep["energy_bound"] == pytest.approx(traj.energy_bound())
    assert rep["within_bound"] is True
    assert rep["energy_drift"] == traj.energy_drift()
    # a smooth 2 s orbit: both integrators agree to 1e-6 throughout
    assert not rep["agreement_diverged"] and rep["agreement_time"] == traj.t[-1]
    json.dumps(rep, allow_nan=False)  # plain JSON


def test_report_of_an_unbounded_run_has_no_bound():
    traj, ref = sam.simulate(0.9, **KW), sam.simulate_reference(0.9, **KW)
    rep = trajectory.trajectory_report(traj, ref)
    assert rep["energy_bound"] is None and rep["energy_bounded"] is False and rep["within_bound"] is None
    json.dumps(rep, allow_nan=False)


def test_page_sections_glue_the_gallery_values_and_print_the_tables():
    traj, ref = sam.simulate(3.0, **KW), sam.simulate_reference(3.0, **KW)
    rep = trajectory.trajectory_report(traj, ref, tol=1e-15)  # diverged: the verdict names the time
    glued, table = trajectory.page_section("outcome", rep, 0.001)
    assert list(glued) == ["status", "t_end", "message"] and glued["status"] == "completed"
    assert glued["message"].data == traj.message  # Markdown, as the gallery pastes it
    assert f"| grid points computed | {len(traj):,} |" in table and f"{traj.t_end:.3f} s" in table
    glued, table = trajectory.page_section("radius", rep, 0.001)
    assert glued["r_max"] == traj.r.max() and glued["energy_bound"].data == f"{report.length(traj.energy_bound())} m"
    assert "| largest $r$ within the bound | yes |" in table
    # the largest radius against the start, by the ledger's one criterion (this run rises 8 mm above r0)
    assert f"| largest $r$ against the start $r_0$ | exceeds $r_0$ by {(traj.r.max() - 1.0) * 1e3:.3g} mm |" in table
    glued, table = trajectory.page_section("energy", rep, 0.0025)
    assert glued == {"energy_drift": rep["energy_drift"]} and "dt = 0.0025 s" in table
    glued, table = trajectory.page_section("agreement", rep, 0.001, t_max=KW["t_max"])
    assert glued == {"agreement_time": rep["agreement_time"], "agreement_tol": 1e-15}
    # the verdict names the tolerance this check applied (the figure's own is another), t typeset as in the prose
    assert (
        f"| verdict | from $t$ = {rep['agreement_time']:.3f} s on, RK4 and DOP853 differ by more than this check's "
        "tolerance, $10^{-15}$ (m in $r$, rad in $\\theta$) |" in table
    )
    # a completed run ran its whole t_max: said from its status and end time, not "ran to 79.999 s"
    assert f"completed: ran the full $t_{{\\max}}$ = {KW['t_max']:g} s (its last step at {ref.t_end:.3f} s)" in table
    assert [line.count("|") for line in table.splitlines()] == [3] * 8  # header, rule, 6 rows


def test_the_excess_over_r0_is_set_against_one_pixel_of_the_figure():
    """wiki-mu2.394 was "a counterexample to r_max <= r0" for 0.51 mm (0.05 %): the page says how large the excess
    is against r0 and against one pixel of the figure's radius axis, measured on the page's own figure."""
    import matplotlib.pyplot as plt

    traj = sam.simulate(2.394, theta0=math.radians(90.0), t_max=20.0)
    fig = trajectory.page_figure(traj)
    per_pixel = trajectory.radius_per_pixel(fig)
    ax = fig.axes[0]
    centre, edge = ax.transData.transform([(0.0, 0.0), (0.0, ax.get_rmax())])
    assert per_pixel == ax.get_rmax() / math.dist(centre, edge) and 1e-3 < per_pixel < 1e-2
    plt.close(fig)
    small = trajectory.excess_note(1.0 + per_pixel / 4, 1.0, per_pixel)
    assert "% of $r_0$: less than one pixel of the figure below" in small and "cannot show the excess" in small
    large = trajectory.excess_note(1.0 + 7 * per_pixel, 1.0, per_pixel)
    assert ": 7 pixels of the figure below" in large and "cannot" not in large
    assert trajectory.excess_note(1.0, 1.0, per_pixel) is None


def test_display_figures_closes_every_figure(capsys):
    import matplotlib.pyplot as plt

    plt.close("all")
    report.display_figures(plt.figure() for _ in range(2))
    assert plt.get_fignums() == []


def test_page_section_of_an_undefined_energy_drift_says_so():
    traj, ref = sam.simulate(3.0, **KW), sam.simulate_reference(3.0, **KW)
    rep = {**trajectory.trajectory_report(traj, ref), "energy_drift": None}  # an overflowed run's
    glued, table = trajectory.page_section("energy", rep, 0.001)
    assert glued == {"energy_drift": None} and "| paper's RK4, dt = 0.001 s | n/a |" in table


def test_page_sections_of_an_unbounded_run_and_a_bad_name():
    traj, ref = sam.simulate(0.9, **KW), sam.simulate_reference(0.9, **KW)
    glued, table = trajectory.page_section("radius", trajectory.trajectory_report(traj, ref), 0.001)
    assert glued["energy_bound"].data.startswith("none ($\\mu \\le 1$")
    assert "| largest $r$ within the bound | not applicable |" in table
    with pytest.raises(ValueError, match="section must be one of outcome, radius, energy, agreement"):
        trajectory.page_section("summary", {}, 0.001)


def test_a_tight_tolerance_gives_an_earlier_agreement_time():
    traj, ref = sam.simulate(3.0, **KW), sam.simulate_reference(3.0, **KW)
    loose = trajectory.trajectory_report(traj, ref, tol=1e-6)
    tight = trajectory.trajectory_report(traj, ref, tol=1e-15)
    assert tight["agreement_diverged"] and tight["agreement_time"] < loose["agreement_time"]


def test_report_refuses_different_grids():
    a = sam.simulate(3.0, theta0=1.0, t_max=1.0, dt=0.01)
    b = sam.simulate_reference(3.0, theta0=1.0, t_max=1.0, dt=0.02)
    with pytest.raises(ValueError, match="grid"):
        trajectory.trajectory_report(a, b)


def test_write_report_is_deterministic(tmp_path):
    traj, ref = sam.simulate(3.0, **KW), sam.simulate_reference(3.0, **KW)
    rep = trajectory.trajectory_report(traj, ref)
    p1 = trajectory.write_report(rep, "x-1", tmp_path / "a", {"mu": 3.0})
    p2 = trajectory.write_report(rep, "x-1", tmp_path / "b", {"mu": 3.0})
    assert p1.name == "x-1.json" and p1.read_bytes() == p2.read_bytes()
    data = json.loads(p1.read_text())
    assert data["figure_id"] == "x-1" and data["report"]["status"] == "completed"
    with pytest.raises(ValueError, match="figure_id"):
        report.report_path("../evil", tmp_path)


def test_page_figure_of_an_overflow_run_still_has_an_image():
    n = 3
    traj = Trajectory(
        t=np.arange(n) * 0.1,
        r=np.ones(n),
        rdot=np.zeros(n),
        theta=np.zeros(n),
        thetadot=np.zeros(n),
        status="overflow",
        t_end=0.2,
        params=SAMParams(2.0),
        initial=InitialState(1.0, 0.0, 0.5, 0.0),
        config=RunConfig(1.0, 0.1, 0.01),
    )
    fig = trajectory.page_figure(traj)
    assert "No figure" in fig.axes[0].get_title()
    assert not fig.axes[0].lines  # the paper draws no trajectory for an overflow


# -- parameters ----------------------------------------------------------------
def test_validate_parameters_converts_degrees():
    kw = trajectory.validate_parameters("a", 2.0, 90.0, 1.0, 0.0, 180.0, 10.0, 0.01, 0.01, 9.8)
    assert kw["theta0"] == pytest.approx(math.pi / 2) and kw["thetadot0"] == pytest.approx(math.pi)


@pytest.mark.parametrize(
    "args, name",
    [
        (("a", -1.0, 90.0, 1.0, 0.0, 0.0, 10.0, 0.01, 0.01, 9.8), "mu"),
        (("a", 2.0, "x", 1.0, 0.0, 0.0, 10.0, 0.01, 0.01, 9.8), "theta0"),
        (("a", 2.0, 90.0, 0.0, 0.0, 0.0, 10.0, 0.01, 0.01, 9.8), "r0"),
        (("a", 2.0, 90.0, 1.0, 0.0, 0.0, 10.0, 20.0, 0.01, 9.8), "dt"),
        (("a", 2.0, 90.0, 1.0, 0.0, 0.0, 10.0, 0.01, 1.5, 9.8), "threshold"),
        (("a b/c", 2.0, 90.0, 1.0, 0.0, 0.0, 10.0, 0.01, 0.01, 9.8), "figure_id"),
    ],
)
def test_validate_parameters_names_the_bad_one(args, name):
    with pytest.raises(ValueError, match=name):
        trajectory.validate_parameters(*args)


#: The parameters the book build gives the figure template (its manifest entry's ``parameters``), beside the run's.
BUILD_PARAMETERS = ("outdir", "catalogue")


def test_template_parameters_match_the_documented_units():
    """papermill --help-notebook documents each parameter with the unit of PARAMETER_DOC."""
    inferred = papermill.inspect_notebook(str(TEMPLATE))
    doc = {name: unit for name, unit, _ in trajectory.PARAMETER_DOC + trajectory.MODEL_DOC}
    assert set(doc) <= set(inferred)
    assert set(inferred) - set(doc) == set(BUILD_PARAMETERS)  # the build's own: where to write, which catalogue
    for name, unit in doc.items():
        assert f"[{unit}]" in inferred[name]["help"], (name, inferred[name]["help"])
    assert all(inferred[name]["help"] for name in BUILD_PARAMETERS)


def test_template_parameters_are_the_catalogue_parameters():
    from sam.book.catalogue import PARAMETERS

    inferred = papermill.inspect_notebook(str(TEMPLATE))
    model = {name for name, _, _ in trajectory.MODEL_DOC}  # the model and its extra parameters (catalogue key model:)
    assert set(PARAMETERS) | {"figure_id", *BUILD_PARAMETERS} | model == set(inferred)
    assert set(load_catalogue()[0].parameters()) | set(BUILD_PARAMETERS) | model == set(inferred)
    assert {k for e in load_catalogue() for k in e.parameters()} | set(BUILD_PARAMETERS) == set(inferred)


def test_template_defaults_are_the_catalogue_defaults():
    inferred = papermill.inspect_notebook(str(TEMPLATE))
    defaults = yaml.safe_load(CATALOGUE_PATH.read_text())["defaults"]
    for name in ("r0", "rdot0", "thetadot0", "dt", "threshold", "g"):
        assert float(inferred[name]["default"]) == float(defaults[name]), name


def test_template_is_committed_without_outputs():
    nb = json.loads(TEMPLATE.read_text())
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert not cell["outputs"] and cell["execution_count"] is None
    params = [c for c in nb["cells"] if "parameters" in c["metadata"].get("tags", [])]
    assert len(params) == 1


def test_parameter_rows():
    rows = trajectory.parameter_rows({"mu": 2.0, "theta0": 90.0})
    assert rows == [
        ("$\\mu$", 2.0, "", "mass ratio M/m", "`mu`"),
        ("$\\theta_0$", 90.0, "deg", "initial angle from the downward vertical", "`theta0`"),
    ]
    with pytest.raises(ValueError, match="unknown parameters"):
        trajectory.parameter_rows({"nu": 1})


def test_markdown_table_escapes_pipes():
    md = report.markdown_table(["a", "b"], [(1, "x|y")])
    assert md.splitlines() == ["| a | b |", "|---|---|", "| 1 | x\\|y |"]


# -- provenance and conclusions helpers ----------------------------------------
def test_versions_and_git():
    versions = dict(report.package_versions(("numpy", "surely-not-a-package-xyz")))
    assert versions["numpy"] == np.__version__ and versions["surely-not-a-package-xyz"] == "not installed"
    npm = dict(report.npm_versions(REPO_ROOT / "package-lock.json"))
    pinned = json.loads((REPO_ROOT / "package.json").read_text())["dependencies"]
    assert npm == pinned
    git = report.git_state(REPO_ROOT)
    assert len(git["commit"]) == 40


def test_execution_rows_order():
    prov = {
        "notebooks": {
            "b": {"kind": "chapter", "seconds": 2, "executed_at": "1"},
            "a": {"kind": "figure", "seconds": 1.5, "executed_at": "2"},
        }
    }
    assert report.execution_rows(prov) == [("a", "figure", 1.5, "2"), ("b", "chapter", 2.0, "1")]


def test_verdict_counts():
    assert report.verdict_counts([{"verdict": "reproduced"}, {"verdict": "partly"}, {"verdict": "reproduced"}]) == {
        "partly": 1,
        "reproduced": 2,
    }
    assert report.verdict_counts({"claims": [{"verdict": "x"}]}) == {"x": 1}
    with pytest.raises(ValueError, match="verdict"):
        report.verdict_counts([{"claim": "no verdict"}])


def test_group_summary_counts():
    entries = load_catalogue()
    groups = load_groups()
    fake = {
        e.id: {
            "status": "singular" if i % 2 else "completed",
            "ref_status": "completed",
            "t_end": 1.0,
            "ref_t_end": 1.0,
            "agreement_time": 0.5,
            "agreement_span": 1.0,
            "agreement_diverged": True,
            "within_bound": True,
        }
        for i, e in enumerate(entries)
    }
    rows = report.outcome_rows(entries, fake)
    summary = report.group_summary(rows, groups)
    assert sum(r[1] for r in summary) == len(entries)
    assert sum(r[2] + r[3] + r[4] for r in summary) == len(entries)
    assert all(r["agreement_fraction"] == 0.5 for r in rows)
    assert sum(r[5] for r in summary) == sum(1 for i in range(len(entries)) if i % 2 == 0)


def test_load_reports_names_the_missing_one(tmp_path):
    with pytest.raises(FileNotFoundError, match=load_catalogue()[0].id):
        report.load_reports(tmp_path, load_catalogue())


def test_png_image_is_one_draw_of_the_figure_at_its_size():
    import matplotlib

    matplotlib.use("agg")
    from matplotlib.figure import Figure

    from sam.book.pages.report import png_image

    fig = Figure(figsize=(2.0, 1.0), dpi=50)
    fig.add_subplot(1, 1, 1).plot([0, 1], [0, 1])
    img = png_image(fig)
    assert img.format == "png" and img.data[:8] == b"\x89PNG\r\n\x1a\n"
    import io

    from PIL import Image

    assert Image.open(io.BytesIO(img.data)).size == (100, 50)  # the figure's own size: no cropping


def test_typeset_numbers_and_sci_md_write_e_notation_as_powers_of_ten():
    from sam.book.pages.report import cut, sci_md, typeset_numbers

    text = (
        "a 1e-09 `2e-05` [x](p1e-05.ipynb) $r (1 + 1e-09)$ commit 12e45ab\n```{dropdown} cases\n- residual "
        "7.83e-09\n```\n"
        "```python\nx = 1e-09\n```\nend -3.5e-10"
    )
    assert typeset_numbers(text) == (
        "a $10^{-9}$ `2e-05` [x](p1e-05.ipynb) $r (1 + 10^{-9})$ commit 12e45ab\n```{dropdown} cases\n"
        "- residual $7.83 \\times 10^{-9}$\n```\n```python\nx = 1e-09\n```\nend $-3.5 \\times 10^{-10}$"
    )
    assert sci_md(6.555e-6, 3).data == "$6.555 \\times 10^{-6}$"
    # a directive's fence of four backticks is prose too, with a fence inside it (the ledger's claim entries:
    # a dropdown holding a table and a dropdown of cases); a longer code fence stays code
    nested = (
        "````{dropdown} claim\nbelow 1e-06\n```{dropdown} cases\n- 7.83e-09\n```\n````\n````python\nx = 1e-09\n````"
    )
    assert typeset_numbers(nested) == (
        "````{dropdown} claim\nbelow $10^{-6}$\n```{dropdown} cases\n- $7.83 \\times 10^{-9}$\n```\n````\n"
        "````python\nx = 1e-09\n````"
    )
    # a directive's closing fence is never read as the opening of a code block (the ledger's "Numbers:" line,
    # after a claim's dropdown of cases, stayed in e-notation); a bare fence after it opens code
    colon = (
        "::::{dropdown} claim\n```{dropdown} cases\n- 7.83e-09\n```\n\nNumbers: 1e-06.\n::::\n```\nx = 1e-09\n```\n2e-3"
    )
    assert typeset_numbers(colon) == (
        "::::{dropdown} claim\n```{dropdown} cases\n- $7.83 \\times 10^{-9}$\n```\n\nNumbers: $10^{-6}$.\n::::\n"
        "```\nx = 1e-09\n```\n0.002"
    )
    # one rule (sam.book.pages.numberformat): an exponent of zero is never written, an exact zero is 0, a
    # power of ten only below 10^-3 or from 10^6 (the ledger printed "error 0.0 x 10^{0}")
    assert typeset_numbers("error 0.0e+00, 1.8e+00, -0.0e+00, 1.352e+05, 1e+06, $1e-04$") == (
        "error 0, 1.8, 0, 135200, $10^{6}$, $10^{-4}$"
    )
    assert sci_md(0.0, 1).data == "0" and sci_md(1.8, 1).data == "1.8"
    assert cut("is $I_p = 6.85 \\times 10^{-6}$ kg m$^2$ with", 20, "\u2026") == "is\u2026"
    assert cut("short", 20) == "short"


def test_a_number_in_a_table_row_is_never_broken_at_its_hyphen():
    """A date (2026-12-24) or a range (p. 24-25) in a narrow cell broke at its hyphen (tests/book/browser/
    test_table_words.py): in a table row it is non-breaking; prose, e-notation and a minus sign keep theirs."""
    text = "| 2026-12-24T11:47Z | p. 24-25 | $10^{-8}$ | -3 | $3-1$ | {ref}`a <paper-nice-4-177>` |\nprose 24-25"
    got = report.unbroken_numbers(text)
    assert got.split("\n")[0] == (
        "| 2026\u201112\u201124T11:47Z | p. 24\u201125 | $10^{-8}$ | -3 | $3-1$ | {ref}`a <paper-nice-4-177>` |"
    )
    assert got.split("\n")[1] == "prose 24-25"


def test_a_damped_page_calls_its_energy_change_the_energy_lost():
    """Review 10: the damped figure's page gave its 43 % energy loss as a "relative energy drift" (an integrator's
    error) and said "Energy conservation confines the motion" of a model whose energy is not conserved."""
    from sam.core.damped import simulate_damped, simulate_damped_reference

    kw = dict(theta0=math.pi / 2, t_max=20.0)
    traj, ref = simulate_damped(3.0, gamma=0.1, **kw), simulate_damped_reference(3.0, gamma=0.1, **kw)
    assert trajectory.dissipates(traj) and not trajectory.dissipates(sam.simulate(3.0, **kw))
    assert not trajectory.dissipates(simulate_damped(3.0, gamma=0.0, **kw))
    rep = trajectory.trajectory_report(traj, ref)
    _, energy = trajectory.page_section("energy", rep, 0.001, dissipating=True)
    assert "relative energy change" in energy and "relative energy drift" not in energy
    assert f"the change, {100 * rep['energy_drift']:.1f}%, is the energy the damping removed" in energy
    _, radius = trajectory.page_section("radius", rep, 0.001, dissipating=True)
    assert "the energy only falls and the bound of a release from rest still holds" in radius
    _, plain = trajectory.page_section("energy", rep, 0.001)
    assert "relative energy drift" in plain and "damping" not in plain
