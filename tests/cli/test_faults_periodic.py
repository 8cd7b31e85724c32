"""The doors of ``python -m sam periodic`` and ``brake-scan`` (issue 13, item 6): a bad option exits 2 with one
line naming the option the user typed and its allowed range, before any integration, with no traceback."""

import re

import pytest

from doors_helpers import assert_refused, run_main, tree

PERIODIC = ["-m", "sam", "periodic", "--mu", "2", "--theta0", "90"]
SCAN = ["-m", "sam", "brake-scan", "--mu-min", "1", "--mu-max", "25"]


@pytest.mark.parametrize(
    "argv, needles",
    [
        # blamed t_max, which the user never gave
        (
            [*PERIODIC, "--max-period", "0"],
            ["--max-period must be > 0 s (got 0.0)", "allowed range: (--dt,", "20000] s"],
        ),
        ([*PERIODIC, "--max-period=-5"], ["--max-period must be > 0 s"]),
        ([*PERIODIC, "--max-period", "1e9"], ["--max-period must be <= 20000 s at --dt = 0.001 s", "allowed range"]),
        ([*PERIODIC, "--max-period", "nan"], ["--max-period must be finite"]),
        ([*PERIODIC, "--dt", "30"], ["--dt must be < --max-period = 20 s (got 30.0)"]),
        ([*PERIODIC, "--dt", "0"], ["--dt must be > 0"]),
        ([*PERIODIC, "--half-width", "3"], ["--half-width must be in (0, --mu) = (0, 2) (got 3.0)"]),
        (["-m", "sam", "periodic", "--mu", "0", "--theta0", "90"], ["--mu must be > 0", "allowed range: (0, inf)"]),
        ([*PERIODIC, "--r0", "-1"], ["--r0 must be > 0"]),
        ([*PERIODIC, "--g", "inf"], ["--g must be finite"]),
        ([*SCAN, "--max-period", "0"], ["--max-period must be > 0 s", "allowed range"]),
        ([*SCAN, "--max-period", "1e9"], ["--max-period must be <= 20000 s"]),
        ([*SCAN, "--dt", "20"], ["--dt must be < --max-period = 15 s"]),
        ([*SCAN, "--mu-min", "0.5"], ["--mu-min must be >= 1 (got 0.5)", "allowed range: [1, --mu-max)"]),
        ([*SCAN, "--mu-max", "0.5"], ["--mu-max must be > --mu-min = 1"]),
        ([*SCAN, "--mu-step", "100"], ["--mu-step must be in (0, --mu-max - --mu-min] = (0, 24]"]),
        ([*SCAN, "--mu-step", "-1e-3"], ["--mu-step must be in (0,"]),
        ([*SCAN, "--g", "0"], ["--g must be > 0"]),
    ],
)
def test_bad_options_are_refused_naming_the_option(tmp_path, argv, needles):
    proc = run_main(*argv, cwd=tmp_path)  # in this process: the point is the message and the status
    err = assert_refused(proc, *needles)
    # option names, not the names of parameters the user never typed
    assert not re.search(r"(?<![\w-])(t_max|max_period|half_width|mu_min|mu_max|mu_step)\b", err), err
    assert proc.stdout == ""  # nothing ran
    assert tree(tmp_path) == set()
