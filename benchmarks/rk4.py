"""Speed of the compiled paper RK4 against the paper's own algorithm, in one run.

Baseline: ``sam.analysis.paper.program1``, the seed paper's Program 1 in plain Python
(numpy scalars, one RK4 step per loop iteration), measured here, now.
Contender: ``sam.simulate`` (numba, compiled once; the compile time is
measured in a fresh cache directory and reported separately).

Both integrate the paper's mu = 2.394, theta0 = 90 deg figure for t_max = 80 s
at dt = 0.001 s (80,000 grid points) and must agree bit for bit.

    python benchmarks/rk4.py [--repeat N]
"""
import argparse
import math
import os
import statistics
import sys
import tempfile
import time

os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="sam-bench-numba-")  # true compile time

import numpy as np  # noqa: E402

import sam  # noqa: E402
from sam.analysis.paper import program1  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20, help="timed runs of the compiled loop")
    ap.add_argument("--baseline-repeat", type=int, default=5, help="timed runs of the plain-Python baseline")
    args = ap.parse_args(argv)
    mu, theta0, t_max, dt = 2.394, math.radians(90.0), 80.0, 0.001
    n_steps = int(t_max / dt) - 1

    t0 = time.perf_counter()
    sam.simulate(mu, theta0=theta0, t_max=2 * dt + dt / 2, dt=dt)  # triggers compilation
    compile_s = time.perf_counter() - t0

    # Interleave the two so that other load on the machine hits both alike.
    fast, slow = [], []
    per_round = max(1, args.repeat // args.baseline_repeat)
    for _ in range(args.baseline_repeat):
        for _ in range(per_round):
            t0 = time.perf_counter()
            traj = sam.simulate(mu, theta0=theta0, t_max=t_max, dt=dt)
            fast.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        v, i_last, status = program1(mu, 1.0, 0.0, theta0, 0.0, step=dt, maxtime=t_max)
        slow.append(time.perf_counter() - t0)

    identical = status == traj.status and np.array_equal(v[: i_last + 1].T, traj.state)
    print(f"case: mu={mu}, theta0=90 deg, t_max={t_max} s, dt={dt} s ({n_steps:,} RK4 steps)")
    print(f"load average (1 min) at the end: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    for label, pick in (("best", min), ("median", statistics.median)):
        t_fast, t_slow = pick(fast), pick(slow)
        print(f"[{label} of {len(slow)} / {len(fast)} runs]")
        print(f"  plain-Python Program 1 (baseline): {t_slow:8.3f} s   ({t_slow / n_steps * 1e9:9.0f} ns/step)")
        print(f"  sam.simulate (numba, compiled):    {t_fast * 1e3:8.2f} ms  ({t_fast / n_steps * 1e9:9.1f} ns/step)")
        print(f"  speed-up: {t_slow / t_fast:.0f}x")
    print(f"compile time (fresh cache, excluded above): {compile_s:.2f} s")
    print(f"bit-identical: {identical}")
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
