"""Shared checks of the fault suite: a bad input exits 2 with one line, no traceback, no file left; and the
columns of the CSV files the doors write (``--csv``, ``save_csv``).

:func:`run` starts ``python ARGV`` in a child process (the real door: interpreter, ``sam/__main__.py``, exit
status of the process). :func:`run_main` runs ``python -m sam ARGV`` in this process (``sam.cli.main``), for
the many cases whose point is the message and the exit status: each child pays the interpreter's, numpy's and
numba's start-up (about half a second of CPU), and the fast tier started over a hundred of them. What a child
would show is kept: stdout and stderr captured, warnings printed to that stderr (every warning, not once per
location), an exception escaping ``main`` printed as the interpreter's traceback with exit status 1.
"""

import contextlib
import io
import os
import subprocess
import sys
import traceback
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
#: The header of the CSV file of each kind of trajectory (one format, ``sam.core.csvfile``), as a reader reads it.
CSV_COLUMNS = {
    "sam": ["t [s]", "r [m]", "rdot [m/s]", "theta [rad]", "thetadot [rad/s]"],
    "pulleys": ["t [s]", "r [m]", "rdot [m/s]", "theta [rad]", "thetadot [rad/s]"],
    "twoswing": [
        "t [s]",
        "r1 [m]",
        "r1dot [m/s]",
        "theta1 [rad]",
        "thetadot1 [rad/s]",
        "theta2 [rad]",
        "thetadot2 [rad/s]",
    ],
}


def run(*argv, cwd=None, timeout=300):
    """``python <argv>`` with this tree's package first on the path."""
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, *argv], capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout)


def run_main(*argv, cwd=None):
    """``python -m sam ARGV[2:]`` run as ``sam.cli.main(ARGV[2:])`` in this process in folder ``cwd``; a
    :class:`subprocess.CompletedProcess` as :func:`run` gives (``ARGV`` starts with ``-m sam``, so that a case
    reads the same either way)."""
    if list(argv[:2]) != ["-m", "sam"]:
        raise ValueError(f"run_main runs 'python -m sam ...' only, not {' '.join(argv[:2])!r}")
    from sam import cli

    out, err = io.StringIO(), io.StringIO()
    with (
        contextlib.chdir(cwd or os.getcwd()),
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
        warnings.catch_warnings(),
    ):
        warnings.simplefilter("always")
        warnings.showwarning = lambda m, c, f, n, file=None, line=None: err.write(
            warnings.formatwarning(m, c, f, n, line)
        )
        try:
            code = cli.main(list(argv[2:])) or 0
        except SystemExit as exc:  # argparse's exit, as the interpreter turns it into a status
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            if exc.code is not None and not isinstance(exc.code, int):
                print(exc.code, file=sys.stderr)
        except Exception:  # what the user would see: the interpreter's traceback, exit status 1
            traceback.print_exc()
            code = 1
    return subprocess.CompletedProcess(["-m", "sam", *argv[2:]], code, out.getvalue(), err.getvalue())


def assert_refused(proc, *needles):
    """Exit 2, exactly one line on stderr containing every needle, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    err = proc.stderr.strip()
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout
    assert len(err.splitlines()) == 1, err
    for n in needles:
        assert n in err, (n, err)
    return err


def tree(path) -> set:
    """Every file and folder under ``path`` (relative), hidden ones included."""
    path = Path(path)
    return {str(p.relative_to(path)) for p in path.rglob("*")}
