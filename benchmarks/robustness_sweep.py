"""The robustness sweep (the orbit's answer per mu) against the plain sweep, measured in the same run.

For every mu of a grid (default: the paper's Program 2 range mu = 1..20 at step 0.02, 951 values; ``--full`` for
its 9,501 values at step 0.002), from rest at 90 deg, t_max = 80 s, dt = 1 ms:

* the plain sweep (``sam.sweep``: the paper's RK4, one summary row per mu);
* the robustness sweep (``sam.sweep(..., robustness=True)``: also the compiled DOP853 at rtol = atol = 1e-12 and
  1e-13 and the verdict), and, on a few values, the same orbit answers with scipy's DOP853 as the baseline.

Prints the time per mu of each, the cost ratio, the per-mu time of scipy's route and the verdict counts.

    .venv/bin/python benchmarks/robustness_sweep.py [--full] [--workers N]
"""

from __future__ import annotations

import argparse
import math
import os
import time

import sam
from sam.analysis import robustness as R
from sam.analysis.sweeps import MuGrid

RUN = dict(theta0=math.radians(90.0), t_max=80.0, dt=0.001)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--full", action="store_true", help="the paper's whole grid (9,501 values)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = p.parse_args(argv)
    grid = MuGrid(1.0, 20.0, 0.002 if args.full else 0.02)
    warm = MuGrid(2.0, 2.1, 0.05)
    sam.sweep(warm, **RUN, workers=1, robustness=True)  # compile and load the caches first
    load = os.getloadavg()[0]
    t = time.perf_counter()
    plain = sam.sweep(grid, **RUN, workers=args.workers)
    t_plain = time.perf_counter() - t
    t = time.perf_counter()
    rob = sam.sweep(grid, **RUN, workers=args.workers, robustness=True)
    t_rob = time.perf_counter() - t
    assert [r.status for r in plain] == [r.status for r in rob]
    few = [2.394, 8.9, 12.0]
    t = time.perf_counter()
    for mu in few:
        R.orbit_answer(mu, **RUN, engine="scipy")
    t_scipy = (time.perf_counter() - t) / len(few)
    t = time.perf_counter()
    for mu in few:
        R.orbit_answer(mu, **RUN)
    t_comp = (time.perf_counter() - t) / len(few)
    n = len(grid)
    counts = {v: sum(r.robustness.robustness == v for r in rob) for v in R.VERDICTS}
    print(
        f"grid: mu = {grid.start:g}..{grid.stop:g} step {grid.step:g} ({n:,} values), from rest at "
        f"{math.degrees(RUN['theta0']):g} deg, t_max = {RUN['t_max']:g} s, dt = {RUN['dt'] * 1e3:g} ms; "
        f"{args.workers} workers, 1-min load average {load:.2f}"
    )
    print(f"  plain sweep (the paper's RK4)              {t_plain:8.2f} s  {t_plain / n * 1e3:7.2f} ms per mu")
    print(f"  robustness sweep (+ DOP853 at 1e-12, 1e-13) {t_rob:8.2f} s  {t_rob / n * 1e3:7.2f} ms per mu")
    print(f"  cost against the plain sweep               {t_rob / t_plain:8.2f}x")
    print(
        f"  orbit answer per mu, one process: compiled {t_comp * 1e3:.1f} ms, scipy's DOP853 {t_scipy * 1e3:.1f} ms "
        f"({t_scipy / t_comp:.0f}x)"
    )
    print(f"  estimated for the paper's 9,501 values:    {t_rob / n * 9501:8.1f} s")
    print("  verdicts: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
