"""Time of one explorer update against the paper's approach, in one run.

An update is what a slider move costs in the kernel: ``sam.book.chapters.explorer``
integrates with the compiled RK4, redraws the reused Agg figure with
``sam.core.figures.draw_paper_axes``, encodes the PNG and rewrites the readout
(``Explorer.update``, triggered here by setting ``sliders["mu"].value``,
exactly as a front end does). The budget is 150 ms at t_max = 80 s,
dt = 0.001 s (80,000 grid points).

Baseline, measured here, now: the paper's approach to the same redraw, i.e.
the plain-Python ``sam.analysis.paper.program1`` and a fresh pyplot figure
(``sam.core.figures.paper_figure``) saved as PNG and closed.

Compilation (numba, in a fresh cache directory) and the first build of the
widgets and figure are excluded from the medians and reported separately.

    python benchmarks/explorer.py [--repeat N] [--baseline-repeat M]

Wall-clock time is what a user waits for, but on a shared machine it also
measures the other processes: the script therefore prints the load average
and the update's CPU time (``time.process_time``, this process only) as well.
Exit status 1 if the median CPU time of an update exceeds the budget, or the
two approaches disagree on the trajectory; the wall-clock verdict is printed.
"""

import io
import math
import os
import statistics
import sys
import tempfile

os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="sam-bench-numba-")  # true compile time

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from _timing import budget_verdict, machine, repeat_options, spread, timed, timed_cpu  # noqa: E402

import sam  # noqa: E402
from sam.analysis.paper import program1  # noqa: E402
from sam.book.chapters import explorer as ex  # noqa: E402
from sam.book.pages import staticexplorer as SE  # noqa: E402
from sam.core.figures import paper_figure  # noqa: E402
from sam.core.integrate import build_run  # noqa: E402
from sam.core.trajectory import Trajectory  # noqa: E402

BUDGET_S = 0.150


def baseline_update(v):
    """The paper's way: plain-Python RK4, then a new figure, saved as PNG."""
    params, initial, config = build_run(
        v["mu"],
        math.radians(v["theta0"]),
        v["r0"],
        v["rdot0"],
        math.radians(v["thetadot0"]),
        v["g"],
        v["t_max"],
        v["dt"],
        v["threshold"],
    )
    y, i_last, status = program1(
        params.mu,
        initial.r0,
        initial.rdot0,
        initial.theta0,
        initial.thetadot0,
        g=params.g,
        step=config.dt,
        maxtime=config.t_max,
        threshold=config.threshold,
    )
    y = y[: i_last + 1]
    traj = Trajectory(
        t=np.arange(len(y)) * config.dt,
        r=y[:, 0],
        rdot=y[:, 1],
        theta=y[:, 2],
        thetadot=y[:, 3],
        status=status,
        t_end=i_last * config.dt,
        params=params,
        initial=initial,
        config=config,
    )
    fig = paper_figure(traj)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return traj, buf.getvalue()


def main(argv=None):
    args = repeat_options(__doc__, argv, repeat=30, baseline_repeat=3)

    T_MAX, DT = 80.0, 0.001  # the paper's figure: 80 s at 1 ms
    _, compile_s = timed(lambda: sam.simulate(2.0, theta0=1.0, t_max=0.0025, dt=0.001))
    e, first_s = timed(lambda: ex.Explorer.from_figure(SE.DEFAULT_FIGURE, t_max=T_MAX, dt=DT))
    v0 = e.values()

    # Alternate between nearby mu values so that every update is a real recompute.
    mus = [v0["mu"] + 0.001 * k for k in (1, 2, 3, 4, 5, 6, 7, 8)]
    times, cpu_times, sim_times = [], [], []
    for i in range(args.repeat):
        wall, cpu = timed_cpu(lambda i=i: setattr(e.sliders["mu"], "value", mus[i % len(mus)]))
        times.append(wall)
        cpu_times.append(cpu)
        sim_times.append(timed(lambda: ex.compute(e.values()))[1])
    assert e.updates == args.repeat + 1

    base = []
    for _ in range(args.baseline_repeat):
        (traj_b, _), dt = timed(lambda: baseline_update(e.values()))
        base.append(dt)
    same = np.array_equal(traj_b.state, e.outcome.trajectory.state) and traj_b.status == e.outcome.trajectory.status

    t_up, t_base = statistics.median(times), statistics.median(base)
    t_sim = statistics.median(sim_times)
    t_cpu = statistics.median(cpu_times)
    n = len(e.outcome.trajectory)
    print(f"case: mu near {v0['mu']}, theta0={v0['theta0']:g} deg, t_max={T_MAX:g} s, dt={DT:g} s ({n:,} points)")
    print(machine())
    print(
        f"baseline (plain-Python Program 1 + fresh pyplot figure -> PNG): {t_base * 1e3:9.1f} ms  (median of "
        f"{len(base)})"
    )
    print(f"explorer update (simulate + redraw + PNG + readout):          {t_up * 1e3:9.1f} ms  ({spread(times, 1e3)})")
    print(f"  its CPU time (this process only):                           {t_cpu * 1e3:9.1f} ms  (median)")
    print(f"  of which compute (validate + sam.simulate):                  {t_sim * 1e3:9.1f} ms  (median)")
    print(
        f"compile (fresh numba cache) {compile_s:.2f} s, first build of widgets + figure {first_s:.2f} s: "
        f"excluded above"
    )
    print(f"speed-up over the baseline: {t_base / t_up:.1f}x   same trajectory: {same}")
    return budget_verdict(BUDGET_S, t_up, t_cpu, same, per_ms=1e3, cpu_statistic="median")


if __name__ == "__main__":
    sys.exit(main())
