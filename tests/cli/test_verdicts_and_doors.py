"""Issue 22, items 5, 6 and 8: no verdict without its data, one validation for every door, messages
that name the right thing. Each test failed on the tree before its fix."""

import math
import warnings

import pytest

import sam
import sam.analysis.sweeps
import sam.book.catalogue
from doors_helpers import assert_refused, run, run_main
from sam.analysis import classify as C


def _traj(mu, theta0_deg, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sam.EquilibriumWarning)
        return sam.simulate(mu, theta0=math.radians(theta0_deg), **kw)


# -- item 5: no verdict without its data ---------------------------------------------------------
def test_a_short_run_is_undetermined_not_quasiperiodic():
    short = C.classify(_traj(1.667, 90, t_max=1.0), lyap_horizon=C.LYAP_MIN_TIME)
    assert short.motion == "undetermined"
    assert "RETURN_MIN_TIME" in short.reason and "t_max = 1 s" in short.reason
    full = C.classify(_traj(1.667, 90), lyap_horizon=C.LYAP_MIN_TIME)  # the default t_max: the same orbit
    assert full.motion == "periodic" and full.reason == ""


def test_an_equilibrium_is_undetermined():
    c = C.classify(_traj(1.0, 0.0), lyap_horizon=C.LYAP_MIN_TIME)
    assert c.motion == "undetermined" and "equilibrium" in c.reason


def test_one_grid_point_is_undetermined():
    t = _traj(1.667, 90, t_max=0.0015)
    assert len(t.t) == 1
    c = C.classify(t, lyap_horizon=C.LYAP_MIN_TIME)
    assert c.motion == "undetermined" and "1 grid point" in c.reason


def test_each_criterion_states_its_minimum_run():
    assert C.RETURN_MIN_TIME > 0 and C.LYAP_MIN_TIME > 0
    assert "RETURN_MIN_TIME" in C.__doc__ and "LYAP_MIN_TIME" in C.__doc__
    assert "undetermined" in C.MOTIONS and "reason" in C.Classification.__dataclass_fields__
    # the CSV of a sweep keeps motion as its last column (the sweep's counts read it there)
    assert tuple(C.Classification.__dataclass_fields__)[-1] == "motion"


@pytest.mark.parametrize("bad", [-1, 0, math.nan, math.inf, True, "200", 1e12])
def test_classify_refuses_a_bad_lyap_horizon(bad):
    t = _traj(1.667, 90, t_max=1.0)
    with pytest.raises(ValueError, match="lyap_horizon") as e:
        C.classify(t, lyap_horizon=bad)
    assert "\n" not in str(e.value) and "t_max" not in str(e.value)


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--mu", "1.667", "--theta0", "90", "--t-max", "1"], "undetermined"),
        (["--mu", "1", "--theta0", "0"], "equilibrium"),
        (["--mu", "1.667", "--theta0", "90", "--t-max", "0.0015"], "1 grid point"),
    ],
)
def test_classify_cli_says_undetermined_with_the_reason(argv, needle):
    proc = run_main("-m", "sam", "classify", *argv, "--lyap-horizon", "20")
    assert proc.returncode == 0, proc.stderr
    (line,) = [x for x in proc.stdout.splitlines() if x.startswith("motion:")]
    assert "undetermined" in line and needle in line


def test_classify_cli_lyap_horizon_names_itself_before_the_run(tmp_path):
    err = assert_refused(
        run_main(*"-m sam classify --mu 1.667 --theta0 90 --t-max 20000 --lyap-horizon 1e12".split(), cwd=tmp_path),
        "--lyap-horizon",
    )
    assert "t_max" not in err and "--dt" not in err


# -- item 6: one validation for every door -------------------------------------------------------
@pytest.mark.parametrize(
    "call, needle",
    [
        (lambda: sam.sweep("12", theta0=1.0), "mus"),
        (lambda: sam.sweep([True], theta0=1.0), "mus[0]"),
        (lambda: sam.sweep(2.0, theta0=1.0), "mus"),
        (lambda: sam.sweep({2.0: 1}, theta0=1.0), "mus"),
        (lambda: sam.simulate(True, theta0=1.0), "mu"),
        (lambda: sam.simulate("3", theta0=1.0), "mu"),
        (lambda: sam.simulate(3.0, theta0="1"), "theta0"),
        (lambda: sam.simulate(3.0, theta0=1.0, dt=True), "dt"),
        (lambda: sam.simulate_reference(True, theta0=1.0), "mu"),
        (lambda: sam.RunSpec.from_degrees(mu=True, theta0=90), "mu"),
        (lambda: sam.RunSpec.from_degrees(mu=2.0, theta0=True), "theta0"),
        (lambda: sam.RunSpec.from_degrees(mu=2.0, theta0="90"), "theta0"),
        (lambda: sam.SAMParams(mu=2.0, g=True), "g"),
        (lambda: sam.analysis.sweeps.MuGrid("1", 2, 0.1), "mu_start"),
        (lambda: sam.analysis.sweeps.MuGrid(1, 2, True), "mu_step"),
    ],
)
def test_the_api_refuses_bools_and_strings_naming_the_parameter(call, needle):
    with pytest.raises((TypeError, ValueError)) as e:
        call()
    assert needle in str(e.value) and "\n" not in str(e.value)
    assert isinstance(e.value, ValueError)  # every door's `except ValueError` sees it (one line, exit 2)


@pytest.mark.slow  # make test only: seconds of its own (issue 23, the fast tier)
def test_papermill_refuses_an_undeclared_parameter(tmp_path):
    proc = run(
        "-m",
        "papermill",
        "notebooks/trajectory.ipynb",
        str(tmp_path / "o.ipynb"),
        "-p",
        "mu_typo",
        "3.3",
        "-p",
        "outdir",
        str(tmp_path),
        cwd=sam.book.catalogue.REPO_ROOT,
    )
    assert proc.returncode != 0
    assert "mu_typo" in proc.stderr and "unknown parameter" in proc.stderr
    assert not (tmp_path / "custom.npz").exists()  # refused in the first code cell, before the run


# -- item 8: messages that name the right thing --------------------------------------------------
@pytest.mark.parametrize(
    "argv, needle",
    [
        (["brake-scan", "--mu-max", "1e15", "--mu-step", "1e-9"], "--mu-step"),
        (["brake-scan", "--dt", "1e-320"], "--dt"),
        (["periodic", "--mu", "2", "--dt", "1e-320", "--theta0", "90"], "--dt"),
        (["trajectory", "--mu", "2", "--theta0", "90", "--dt", "1e-320"], "--dt"),
        (["brake-scan", "--theta0", "1e9"], "--theta0"),
        (["periodic", "--mu", "2", "--theta0", "1e9"], "--theta0"),
        (["trajectory", "--mu", "-1", "--theta0", "90"], "--mu"),
        (["classify", "--mu", "2", "--theta0", "90", "--lyap-horizon", "-1"], "--lyap-horizon"),
    ],
)
def test_cli_messages_name_the_option_as_typed(tmp_path, argv, needle):
    err = assert_refused(run_main("-m", "sam", *argv, cwd=tmp_path), needle)
    assert "Traceback" not in err


def test_a_300_byte_file_name_is_refused_before_the_run(tmp_path):
    assert_refused(
        run_main(*"-m sam trajectory --mu 2 --theta0 90 --t-max 20000 --csv".split(), "n" * 300 + ".csv", cwd=tmp_path),
        "--csv",
        "too long",
    )
    assert list(tmp_path.iterdir()) == []


def test_a_300_byte_folder_name_is_refused_before_the_run(tmp_path):
    assert_refused(
        run_main(
            *"-m sam sweep --mu-start 1 --mu-stop 20 --mu-step 0.002 --theta0 90 --t-max 80 --out".split(),
            "n" * 300,
            cwd=tmp_path,
        ),
        "--out",
        "too long",
    )
    assert list(tmp_path.iterdir()) == []


def test_a_sweep_grid_too_large_for_decimal_is_refused(tmp_path):
    assert_refused(
        run_main(*"-m sam sweep --mu-start 1 --mu-stop 1e308 --mu-step 1 --theta0 90 --out o".split(), cwd=tmp_path),
        "--mu-stop",
        "cap",
    )


def _manifest(tmp_path, old, new):
    """A copy of the repository's manifest with ``old`` replaced by ``new`` (once)."""
    from sam.book.build.manifest import CHAPTERS_PATH

    text = CHAPTERS_PATH.read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    p = tmp_path / "chapters.yml"
    p.write_text(text.replace(old, new), encoding="utf-8")
    return p


def _refused(path, match):
    from sam.book.build.manifest import load_manifest
    from sam.book.catalogue import REPO_ROOT

    with pytest.raises(ValueError, match=match) as exc:
        load_manifest(path, notebooks=REPO_ROOT / "notebooks")
    assert "\n" not in str(exc.value)


def test_a_page_given_twice_is_refused(tmp_path):
    _refused(
        _manifest(
            tmp_path, "  explorer: {part: Explorer}\n", "  explorer: {part: Explorer}\n  explorer: {part: Sweeps}\n"
        ),
        "the key 'explorer' is given twice",
    )


def test_a_typo_in_a_part_is_refused_not_moved(tmp_path):
    _refused(
        _manifest(tmp_path, "explorer: {part: Explorer}", "explorer: {part: Explorer2}"),
        "'explorer': part 'Explorer2' is not one of",
    )


def test_a_page_without_its_part_is_refused(tmp_path):
    _refused(_manifest(tmp_path, "explorer: {part: Explorer}", "explorer: {}"), "'explorer' needs 'part:'")


def test_the_root_and_the_figure_template_take_no_part(tmp_path):
    _refused(_manifest(tmp_path, "  findings: {", "  findings: {part: Sweeps, "), "'findings' takes no 'part:'")


def test_a_template_without_an_entry_is_refused(tmp_path):
    _refused(_manifest(tmp_path, "  explorer: {part: Explorer}\n", ""), r"explorer\.ipynb of notebooks/ have no entry")


@pytest.mark.parametrize(
    "entry",
    ["just a string", "[1, 2]", "{id: 3, source: s, where: w, wording: x, text: t, readings: [], check: c, rule: r}"],
)
def test_a_claims_entry_of_the_wrong_shape_is_named(tmp_path, entry):
    from sam.book.ledger import claims as L

    p = tmp_path / "claims.yml"
    p.write_text(f"sources: {{s: x}}\nclaims:\n  - {entry}\n")
    with pytest.raises(ValueError, match=r"claims\[0\]") as e:
        L.load_claims(p)
    assert "\n" not in str(e.value)


def test_the_explorer_names_an_unknown_start_figure():
    from sam.book.chapters.explorer import Explorer

    with pytest.raises(ValueError, match="start_figure: no figure 'nope'") as e:
        Explorer.from_figure("nope", parameter="start_figure")
    assert isinstance(e.value, KeyError)  # still a lookup error for the callers that catch one


def test_the_pdf_checks_chromium_and_out_before_the_build(tmp_path, monkeypatch):
    from sam.book.build import pdf

    def build(*a, **k):
        raise AssertionError("the HTML build started")

    monkeypatch.setattr(pdf, "build_singlehtml", build)
    monkeypatch.setattr(pdf, "CHROMIUM", tmp_path / "no-chromium")
    with pytest.raises(pdf.PdfError, match="no-chromium"):
        pdf.build_pdf(out=tmp_path / "x.pdf")
    monkeypatch.undo()
    monkeypatch.setattr(pdf, "build_singlehtml", build)
    (tmp_path / "d").mkdir()
    assert pdf.main(["--out", str(tmp_path / "d")]) == 2


def test_a_lyap_horizon_too_short_names_itself_not_renorm(tmp_path):
    err = assert_refused(
        run_main(*"-m sam classify --mu 2 --theta0 90 --t-max 0.01 --lyap-horizon 0.02".split(), cwd=tmp_path),
        "--lyap-horizon",
    )
    assert "renorm must" not in err


def test_the_two_swing_angles_have_the_sams_bound():
    from sam.core.twoswing import simulate_twoswing

    with pytest.raises(ValueError, match="theta1_0 must be in"):
        simulate_twoswing(1.0, 1.0, theta1_0=1e308, theta2_0=0.0)
