"""The paper's Program 2 (a sweep over mu with one image per mu) against ``sam.analysis.sweeps``, in one run.

Case: theta0 = 90 deg from rest, r0 = 1 m, t_max = 80 s, dt = 0.001 s
(80,000 grid points), the paper's grid mu = 1 to 20 in steps of 0.002
(9,501 values).

Baseline, measured here, now, on a small subset (``--baseline-mus``, 3 values
spread over the range): the paper's approach, i.e. the plain-Python RK4
``sam.analysis.paper.program1`` and a fresh pyplot figure per mu
(``sam.core.figures.paper_figure``) saved as PNG and closed.

This package, measured on the same machine in the same run:

* the full sweep without images (``sam.analysis.sweeps.run_to_directory``, the code
  behind ``python -m sam sweep``, streaming summary rows to a temporary
  directory) with ``--workers`` processes; budget 60 s;
* the summary kernel against the route it replaced, in one process on an
  evenly spaced subset of the grid (``--kernel-step``): ``sam.simulate`` then
  ``SweepRow.from_trajectory`` per mu (store the trajectory, then numpy
  reductions) against ``sam.analysis.sweeps.summary_rows`` (the compiled kernel
  with 1, 2 and 4 interleaved lanes, summary on the fly); CPU time, ns per
  RK4 step per lane, and the ratio; the rows must be equal;
* images: the same, with ``--images``, on an evenly spaced subset of the grid
  (``--image-step``), minus the time of that subset without images, per
  image (wall time with all workers busy); budget 50 ms per image. The render
  time per image in one process (no integration) is printed too;
* diagnostics: the same sweep routine on an evenly spaced subset
  (``--diag-step``) with ``diagnostics=True`` (``sam.analysis.classify.classify`` of
  every trajectory, default Lyapunov horizon) against without, same workers,
  same run, one after the other: wall and CPU time per mu and their ratio; the
  summary columns of the two must be equal. No budget (opt-in mode).

* Dask: the same sweep routine on an evenly spaced subset (``--cluster-step``)
  in this process (``workers=1``) and with ``executor=`` a Dask LocalCluster
  of 1 and of 2 worker processes (``sam.analysis.cluster.dask_executor``), interleaved,
  best of 2: wall time, speed-up and efficiency (in-process time / (workers x
  wall time)); the summaries must be byte-identical. No budget.

    python benchmarks/sweep.py [--workers N] [--quick] [--diag-step S] [--cluster-step S]

``--quick`` times the sweep on every 10th grid value instead of all 9,501 (and
says so). Exit status 1 if a budget is missed or the two approaches disagree
on a trajectory's outcome.
"""

import argparse
import dataclasses
import math
import os
import resource
import shutil
import statistics
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sam  # noqa: E402
from sam.analysis.classify import LYAP_HORIZON  # noqa: E402
from sam.analysis.paper import program1  # noqa: E402
from sam.analysis.sweeps import (  # noqa: E402,E501
    DEFAULT_CHUNK_SIZE,
    SWEEP_LANES,
    MuGrid,
    PaperImageWriter,
    SweepRow,
    read_summary,
    run_to_directory,
    summary_rows,
)
from sam.core.figures import paper_figure  # noqa: E402

SWEEP_BUDGET_S = 60.0
IMAGE_BUDGET_S = 0.050
RUN = dict(theta0=math.pi / 2, r0=1.0, rdot0=0.0, thetadot0=0.0, g=9.8, t_max=80.0, dt=0.001, threshold=0.01)


def baseline_one(mu, out_png):
    """The paper's way for one mu: plain-Python RK4, then a fresh figure saved as PNG."""
    c0, t0 = time.process_time(), time.perf_counter()
    y, i_last, status = program1(
        mu,
        RUN["r0"],
        RUN["rdot0"],
        RUN["theta0"],
        RUN["thetadot0"],
        g=RUN["g"],
        step=RUN["dt"],
        maxtime=RUN["t_max"],
        threshold=RUN["threshold"],
    )
    t1, c1 = time.perf_counter(), time.process_time()
    traj = sam.simulate(mu, **RUN)  # the same arrays (tested bit-identical), as a Trajectory for the figure
    assert np.array_equal(traj.state.T, y[: i_last + 1]), f"mu={mu}: program1 and sam.simulate differ"
    t2 = time.perf_counter()
    fig = paper_figure(traj)
    fig.savefig(out_png, format="png")
    plt.close(fig)
    t3 = time.perf_counter()
    return t1 - t0, t3 - t2, c1 - c0, status


def _cpu():
    """CPU seconds (user + system) of this process and of its finished children (the workers)."""
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime


def timed_sweep(grid, workers, images, tmp, diagnostics=False, chunk_size=DEFAULT_CHUNK_SIZE):
    """Wall and CPU time of a sweep (the pool is shut down, so its workers' CPU time is counted)."""
    out = os.path.join(tmp, f"sweep-{len(grid)}-{int(images)}-{int(diagnostics)}")
    shutil.rmtree(out, ignore_errors=True)
    c0, t0 = _cpu(), time.perf_counter()
    rep = run_to_directory(
        grid, out, **RUN, images=images, workers=workers, diagnostics=diagnostics, chunk_size=chunk_size
    )
    wall, cpu = time.perf_counter() - t0, _cpu() - c0
    return wall, cpu, rep


def cluster_comparison(grid, tmp, workers=(1, 2), chunk_size=16, repeats=2):
    """Wall time of the same sweep in this process and on Dask LocalClusters of 1 and 2
    worker processes (``sam.analysis.cluster.dask_executor``), interleaved, best of ``repeats``.

    Each cluster is started, and its workers warmed (kernel loaded, one tiny sweep),
    before its timing; the start is timed separately. Returns ``(in_process_s,
    {n: (wall_s, start_s)}, summaries_equal)``.
    """
    from sam.analysis.cluster import dask_executor

    def once(name, **kw):
        out = os.path.join(tmp, f"cluster-{name}")
        shutil.rmtree(out, ignore_errors=True)
        t0 = time.perf_counter()
        rep = run_to_directory(grid, out, **RUN, chunk_size=chunk_size, progress=False, **kw)
        with open(rep.summary_path, "rb") as fh:
            return time.perf_counter() - t0, fh.read()

    base, ref = math.inf, None
    timings, equal = {n: (math.inf, math.inf) for n in workers}, True
    for _ in range(repeats):
        wall, got = once("in-process", workers=1)
        base, ref = min(base, wall), got
        for n in workers:
            t0 = time.perf_counter()
            with dask_executor(local_workers=n) as ex:
                start = time.perf_counter() - t0
                sam.sweep(grid.values(0, 2 * n), **dict(RUN, t_max=0.01), executor=ex.executor, chunk_size=1)
                wall, got = once(f"dask-{n}", executor=ex.executor, max_pending=ex.max_pending)
            timings[n] = (min(timings[n][0], wall), min(timings[n][1], start))
            equal = equal and got == ref
    return base, timings, equal


def kernel_comparison(mus, lanes=(1, 2, 4), repeats=2):
    """CPU seconds per RK4 step (per lane) of the old per-trajectory route and of the kernel, one process.

    Returns ``(steps, old_s, {lanes: s}, equal)``; each time is the best of ``repeats`` runs.
    """
    run = {k: v for k, v in RUN.items()}
    summary_rows(mus[:1], dict(run, t_max=2.5 * run["dt"]))  # load the kernel
    old, ours, rows_old = math.inf, {k: math.inf for k in lanes}, None
    equal = True
    for _ in range(repeats):
        c0 = time.process_time()
        rows_old = [SweepRow.from_trajectory(sam.simulate(mu, **run)) for mu in mus]
        old = min(old, time.process_time() - c0)
        for k in lanes:
            c0 = time.process_time()
            rows = summary_rows(mus, run, lanes=k)
            ours[k] = min(ours[k], time.process_time() - c0)
            equal = equal and rows == rows_old
    steps = sum(r.n_points - 1 for r in rows_old)
    return steps, old, ours, equal


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)), help="worker processes")
    ap.add_argument(
        "--baseline-mus",
        type=float,
        nargs="+",
        default=[2.0, 10.5, 19.0],
        help="mu values timed with the paper's approach",
    )
    ap.add_argument(
        "--image-step", type=float, default=0.05, help="grid step of the image subset (default 0.05: 381 images)"
    )
    ap.add_argument("--quick", action="store_true", help="time the sweep on every 10th grid value only")
    ap.add_argument(
        "--kernel-step",
        type=float,
        default=0.1,
        help="grid step of the kernel comparison subset (default 0.1: 191 values)",
    )
    ap.add_argument(
        "--diag-step", type=float, default=0.25, help="grid step of the diagnostics subset (default 0.25: 77 values)"
    )
    ap.add_argument(
        "--cluster-step",
        type=float,
        default=0.05,
        help="grid step of the Dask comparison (default 0.05: 381 values; 0 skips it)",
    )
    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.exit(2, "error: --workers must be >= 1\n")

    full = MuGrid(1.0, 20.0, 0.002)
    grid = MuGrid(1.0, 20.0, 0.02) if args.quick else full
    img_grid = MuGrid(1.0, 20.0, args.image_step)
    sam.simulate(2.0, **dict(RUN, t_max=0.0025))  # compile / load the kernel outside the timings

    tmp = tempfile.mkdtemp(prefix="sam-bench-sweep-")
    try:
        # -- baseline --------------------------------------------------------------
        comp, figs, comp_cpu, statuses = [], [], [], []
        for mu in args.baseline_mus:
            c, f, cc, s = baseline_one(mu, os.path.join(tmp, f"paper-{mu}.png"))
            comp.append(c)
            figs.append(f)
            comp_cpu.append(cc)
            statuses.append(s)
        base_mu = statistics.mean(comp) + statistics.mean(figs)
        ours_rows = sam.sweep(args.baseline_mus, **RUN, workers=1)
        same = [r.status for r in ours_rows] == statuses

        # -- this package ---------------------------------------------------------------
        load0 = os.getloadavg()[0]
        wall, cpu, rep = timed_sweep(grid, args.workers, False, tmp)
        total_steps = sum(r.n_points - 1 for r in read_summary(rep.summary_path))
        wall_noimg_sub, _, _ = timed_sweep(img_grid, args.workers, False, tmp)
        wall_img_sub, cpu_img_sub, rep_img = timed_sweep(img_grid, args.workers, True, tmp)
        per_image = (wall_img_sub - wall_noimg_sub) / max(1, rep_img.images)

        diag_grid = MuGrid(1.0, 20.0, args.diag_step)
        # small chunks, so that both workers stay busy on a subset of a few dozen values
        d_wall0, d_cpu0, d_rep0 = timed_sweep(diag_grid, args.workers, False, tmp, chunk_size=4)
        d_wall1, d_cpu1, d_rep1 = timed_sweep(diag_grid, args.workers, False, tmp, diagnostics=True, chunk_size=4)
        d_rows0, d_rows1 = read_summary(d_rep0.summary_path), read_summary(d_rep1.summary_path)
        d_equal = [dataclasses.replace(r, diagnostics=None) for r in d_rows1] == d_rows0

        k_steps, k_old, k_ours, k_equal = kernel_comparison(MuGrid(1.0, 20.0, args.kernel_step).values())
        c_equal = True
        if args.cluster_step > 0:
            c_grid = MuGrid(1.0, 20.0, args.cluster_step)
            c_base, c_times, c_equal = cluster_comparison(c_grid, tmp)

        writer = PaperImageWriter()
        trajs = [sam.simulate(mu, **RUN) for mu in img_grid.values(0, 40)]
        writer.png(trajs[0])
        render = []
        for traj in trajs:
            if traj.status != "overflow":
                t0 = time.perf_counter()
                writer.png(traj)
                render.append(time.perf_counter() - t0)
        render_med = statistics.median(render)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    ours_mu = wall / len(grid)
    ours_mu_img = ours_mu + per_image
    n_full = len(full)
    print(
        f"case: theta0 = {math.degrees(RUN['theta0']):g} deg from rest, t_max = {RUN['t_max']:g} s, "
        f"dt = {RUN['dt']:g} s; paper's grid mu = {full.start:g}..{full.stop:g} step {full.step:g} ({n_full:,} values)"
    )
    print(
        f"machine: {os.cpu_count()} CPUs, {args.workers} workers; 1-min load average {load0:.2f} before the sweep, "
        f"{os.getloadavg()[0]:.2f} at the end (other jobs on the machine slow every number here)"
    )
    print()
    print(f"baseline, the paper's approach, on {len(args.baseline_mus)} values of mu {args.baseline_mus}:")
    print(f"  plain-Python RK4 (sam.analysis.paper.program1)       {statistics.mean(comp) * 1e3:9.1f} ms per mu")
    print(f"  fresh pyplot figure -> PNG                   {statistics.mean(figs) * 1e3:9.1f} ms per image")
    print(
        f"  per mu with image                            {base_mu * 1e3:9.1f} ms"
        f"  -> {base_mu * n_full / 3600:.2f} h for the {n_full:,} values (the paper reports ~3 h on an i3)"
    )
    print()
    what = (
        f"every 10th value ({len(grid):,} values, --quick)" if args.quick else f"the full grid ({len(grid):,} values)"
    )
    print(f"sam.analysis.sweeps on {what}, no images:")
    print(f"  wall time                                    {wall:9.2f} s  ({rep.statuses})")
    print(f"  per mu (wall / values)                       {ours_mu * 1e3:9.2f} ms")
    print(
        f"  CPU time, all processes                      {cpu:9.2f} s  ({cpu / len(grid) * 1e3:.2f} ms per mu; "
        f"{cpu / args.workers:.1f} s of wall time if the {args.workers} workers had the CPUs to themselves)"
    )
    print(
        f"  CPU time per RK4 step per lane                {cpu / total_steps * 1e9:9.1f} ns  "
        f"({total_steps:,} steps, {SWEEP_LANES} lanes per kernel)"
    )
    print(
        f"summary kernel vs the route it replaced, one process, mu = 1..20 step {args.kernel_step:g} "
        f"({k_steps:,} steps), CPU time, best of 2:"
    )
    print(f"  sam.simulate + SweepRow.from_trajectory      {k_old:9.2f} s  {k_old / k_steps * 1e9:7.1f} ns per step")
    for k, c in k_ours.items():
        print(
            f"  sam.analysis.sweeps.summary_rows, {k} lane{'s' if k > 1 else ' '}             {c:9.2f} s  "
            f"{c / k_steps * 1e9:7.1f} ns per step per lane  ({k_old / c:.2f}x; {k_ours[1] / c:.2f}x vs 1 lane)"
        )
    print(f"  rows equal: {k_equal}")
    print(f"images on mu = 1..20 step {args.image_step:g} ({rep_img.images} images), {args.workers} workers busy:")
    print(
        "  (chunks with images integrate with sam.simulate, chunks without use the faster kernel: "
        "the difference counts both the image and that)"
    )
    print(
        f"  sweep with images {wall_img_sub:.2f} s - without {wall_noimg_sub:.2f} s, per image  "
        f"{per_image * 1e3:9.2f} ms"
    )
    print(f"  render + PNG in one process (median of {len(render)})     {render_med * 1e3:9.2f} ms")
    n_d = len(diag_grid)
    print(
        f"diagnostics (sam.analysis.classify per mu, Lyapunov horizon {LYAP_HORIZON:g} s) on mu = 1..20 step "
        f"{args.diag_step:g} ({n_d} values), {args.workers} workers, chunks of 4, same run:"
    )
    print(
        f"  without diagnostics (summary kernel)         {d_wall0 / n_d * 1e3:9.2f} ms per mu wall, "
        f"{d_cpu0 / n_d * 1e3:.2f} ms CPU"
    )
    print(
        f"  with --diagnostics (simulate + classify)     {d_wall1 / n_d * 1e3:9.2f} ms per mu wall, "
        f"{d_cpu1 / n_d * 1e3:.2f} ms CPU"
    )
    print(
        f"  cost ratio with / without                    {d_wall1 / d_wall0:9.2f}x wall, "
        f"{d_cpu1 / d_cpu0:.2f}x CPU; motions {d_rep1.motions}"
    )
    print(
        f"  projected full {n_full:,}-value sweep with diagnostics: {d_wall1 / n_d * n_full:.0f} s wall; "
        f"summary columns equal: {d_equal}"
    )
    if args.cluster_step > 0:
        n_c = len(c_grid)
        print(
            f"Dask (sam.analysis.cluster, LocalCluster of worker processes, 1 thread each) on mu = 1..20 step "
            f"{args.cluster_step:g} ({n_c} values, chunks of 16), same run, interleaved, best of 2; "
            f"efficiency = in-process time / (workers x wall time):"
        )
        print(f"  in-process executor (workers=1)              {c_base:9.2f} s wall")
        for n, (w, st) in c_times.items():
            print(
                f"  Dask, {n} worker process{'es' if n > 1 else '  '}                     {w:9.2f} s wall  "
                f"speed-up {c_base / w:.2f}x, efficiency {c_base / (n * w):.2f}  (cluster start {st:.1f} s, not "
                f"counted)"
            )
        print(
            f"  summary.csv byte-identical to in-process: {c_equal}  "
            f"({os.cpu_count()} CPUs on this machine: with fewer free CPUs than workers, efficiency drops)"
        )
    print()
    print(
        f"speed-up per mu without images (program1 vs sweep): {statistics.mean(comp) / ours_mu:8.1f}x wall, "
        f"{statistics.mean(comp_cpu) / (cpu / len(grid)):.1f}x CPU time (less sensitive to other jobs)"
    )
    print(f"speed-up per mu with an image each:                  {base_mu / ours_mu_img:8.1f}x")
    print(
        f"projected full sweep with images: {n_full * ours_mu_img:.1f} s; same outcomes on the baseline subset: {same}"
    )
    est_full = wall if not args.quick else ours_mu * n_full
    ok_sweep = est_full <= SWEEP_BUDGET_S
    ok_img = per_image <= IMAGE_BUDGET_S
    label = "measured" if not args.quick else "projected from --quick"
    print(
        f"budget {SWEEP_BUDGET_S:.0f} s for the full sweep: {'met' if ok_sweep else 'MISSED'} ({label} "
        f"{est_full:.1f} s)"
    )
    print(f"budget {IMAGE_BUDGET_S * 1e3:.0f} ms per image: {'met' if ok_img else 'MISSED'} ({per_image * 1e3:.1f} ms)")
    return 0 if (ok_sweep and ok_img and same and k_equal and d_equal and c_equal) else 1


if __name__ == "__main__":
    sys.exit(main())
