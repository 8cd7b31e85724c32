"""The command line's doors (issue 13, items 5, 6, 8, 9): every bad input exits 2 with one line naming the
option the user typed, before any integration, with no traceback and no file left behind."""

import socket

import numpy as np
import pytest

from doors_helpers import assert_refused, run, run_main, tree

TRAJ = ["-m", "sam", "trajectory", "--mu", "2.394", "--theta0", "90"]
# a long run (20 million points): a refusal must come before it, in well under its time
LONG = ["--t-max", "20000"]


def _refused(tmp_path, argv, *needles):
    # in this process (sam.cli.main): the point is the message, the status and what is left; the real door (a
    # child ``python -m sam``) is run by the cases below that call ``run``
    before = tree(tmp_path)
    proc = run_main(*argv, cwd=tmp_path)
    err = assert_refused(proc, *needles)
    assert proc.stdout == ""  # nothing ran: no paper's message, no summary
    assert tree(tmp_path) == before, "a file was left behind"
    return err


# -- item 5: outputs checked before the run --------------------------------------------
def test_figure_into_a_missing_folder(tmp_path):
    _refused(tmp_path, [*TRAJ, *LONG, "-o", "/nonexistent/dir/fig.png"], "-o", "/nonexistent/dir", "does not exist")


def test_csv_pointing_at_a_directory(tmp_path):
    (tmp_path / "d").mkdir()
    _refused(tmp_path, [*TRAJ, *LONG, "--csv", "d"], "--csv", "is a directory")


def test_figure_and_csv_the_same_file(tmp_path):
    _refused(tmp_path, [*TRAJ, *LONG, "-o", "x.png", "--csv", "x.png"], "-o", "--csv", "same file")


def test_figure_and_csv_the_same_file_through_a_symlink(tmp_path):
    (tmp_path / "x.png").write_bytes(b"keep")
    (tmp_path / "y.png").symlink_to(tmp_path / "x.png")
    _refused(tmp_path, [*TRAJ, *LONG, "--output", "x.png", "--csv", "y.png"], "--output", "--csv", "same file")
    assert (tmp_path / "x.png").read_bytes() == b"keep"


def test_unsupported_figure_format(tmp_path):
    _refused(tmp_path, [*TRAJ, *LONG, "-o", "fig.xyz"], "-o", "unsupported figure format 'xyz'", "png")


def test_csv_under_a_regular_file(tmp_path):
    (tmp_path / "f").write_text("x")
    _refused(tmp_path, [*TRAJ, *LONG, "--csv", "f/d.csv"], "--csv", "is not a directory")


def test_csv_in_proc(tmp_path):
    _refused(tmp_path, [*TRAJ, *LONG, "--csv", "/proc/d.csv"], "--csv", "cannot write")


SWEEP = "-m sam sweep --mu-start 1 --mu-stop 20 --mu-step 0.002 --theta0 90 --t-max 80 -q".split()


@pytest.mark.parametrize(
    "out, needle",
    [
        ("/proc/sam-sweep-out", "cannot create"),
        ("f/sub", "is a file, not a directory"),
        ("f", "exists and is not a directory"),
    ],
)
def test_sweep_out_impossible(tmp_path, out, needle):
    (tmp_path / "f").write_text("x")
    _refused(tmp_path, [*SWEEP, "--out", out], "--out", needle)


# -- item 8: smaller doors -------------------------------------------------------------------
def test_lyap_horizon_without_diagnostics_is_refused(tmp_path):
    _refused(tmp_path, [*SWEEP, "--out", "o", "--lyap-horizon", "5"], "--lyap-horizon", "--diagnostics")


@pytest.mark.parametrize("content", ["{not json", "", "[1, 2]", '{"format": 1}', "\xff\xfe"])
def test_corrupt_sweep_json_on_resume_names_the_file(tmp_path, content):
    out = tmp_path / "o"
    out.mkdir()
    (out / "sweep.json").write_bytes(content.encode("latin-1"))
    before = tree(tmp_path)
    proc = run_main(*SWEEP, "--out", "o", "--resume", cwd=tmp_path)
    assert_refused(proc, "--resume", "sweep.json", "corrupt")
    assert tree(tmp_path) == before


def test_argparse_type_errors_are_one_line(tmp_path):
    err = _refused(tmp_path, [*TRAJ, "--dt", "fast"], "--dt", "invalid float value: 'fast'")
    assert "usage:" not in err
    err = _refused(tmp_path, ["-m", "sam", "sweep", "--mu-start", "1"], "required")
    assert "usage:" not in err


@pytest.mark.parametrize(
    "value, message",
    [
        ("-inf", "mu must be finite"),
        ("-1e-3", "mu must be > 0"),
        ("-1E3", "mu must be > 0"),
        ("-nan", "mu must be finite"),
        ("-.5", "mu must be > 0"),
    ],
)
def test_negative_numbers_in_any_notation_are_values(tmp_path, value, message):
    spaced = _refused(tmp_path, ["-m", "sam", "trajectory", "--theta0", "90", "--mu", value], message)
    joined = _refused(tmp_path, ["-m", "sam", "trajectory", "--theta0", "90", f"--mu={value}"], message)
    assert spaced == joined


def test_a_negative_initial_angle_with_a_space(tmp_path):
    proc = run("-m", "sam", "trajectory", "--mu", "2", "--theta0", "-9e1", "--t-max", "1", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize(
    "argv, needles",
    [
        (["serve", "--port", "abc"], ["--port", "invalid int value: 'abc'"]),
        (["serve", "--port"], ["--port", "expected one argument"]),
        (["serve", "--colour", "red"], ["unrecognized arguments: --colour red"]),
    ],
)
def test_explorer_argparse_errors_are_one_line(tmp_path, argv, needles):
    err = _refused(tmp_path, ["-m", "sam", "book", "explore", *argv], "python -m sam book explore", *needles)
    assert "usage:" not in err


def test_explorer_refuses_a_taken_port(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        proc = run("-m", "sam", "book", "explore", "--port", str(port), cwd=tmp_path, timeout=60)
    assert_refused(proc, f"--port {port}", "taken")
    assert "running at" not in proc.stdout


# -- item 6: numerical edge cases -----------------------------------------------------------
def test_huge_t_max_says_the_count_in_three_digits(tmp_path):
    err = _refused(tmp_path, [*TRAJ, "--t-max=1e300"], "t_max", "about 1e+303 grid points", "larger dt")
    assert len(err) < 300


def test_huge_theta0_is_refused_not_garbage(tmp_path):
    _refused(tmp_path, ["-m", "sam", "trajectory", "--mu", "2", "--theta0", "1e20"], "theta0", "degrees")


def test_an_overflowing_run_says_undefined_without_numpy_warnings(tmp_path):
    proc = run(
        *["-m", "sam", "trajectory", "--mu", "10", "--theta0", "-90", "--t-max", "80", "--threshold", "0"], cwd=tmp_path
    )
    assert proc.returncode == 0, proc.stderr
    assert "RuntimeWarning" not in proc.stderr and "Traceback" not in proc.stderr
    summary = proc.stdout.strip().splitlines()[-1]
    assert "status=overflow" in summary
    assert "nan" not in summary and "undefined" in summary and "overflowed" in summary


# -- item 9: the CSV is readable by a CSV reader ------------------------------------------------
def test_pandas_reads_named_columns_with_units(tmp_path):
    import math

    import pandas as pd  # pinned in requirements.txt (a test dependency): the reader users read it with

    import sam

    proc = run(*TRAJ, "--t-max", "5", "--csv", "d.csv", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    df = pd.read_csv(tmp_path / "d.csv", comment="#")
    assert list(df.columns) == ["t [s]", "r [m]", "rdot [m/s]", "theta [rad]", "thetadot [rad/s]"]
    traj = sam.simulate(2.394, theta0=math.radians(90), t_max=5.0)
    assert len(df) == len(traj)
    for col, arr in zip(df.columns, (traj.t, traj.r, traj.rdot, traj.theta, traj.thetadot), strict=True):
        assert np.array_equal(df[col].to_numpy(), arr), col  # 17 digits: exact round trip
    meta = [ln[2:] for ln in (tmp_path / "d.csv").read_text().splitlines() if ln.startswith("# ")]
    assert "theta0 [rad] = 1.5707963267948966" in meta
    assert "status = completed" in meta and "mu [-] = 2.394" in meta
