"""Time of one update of the static book's explorer (JavaScript, in headless chromium)
against one update of the Python explorer, measured in the same run.

The static explorer (``book/_static/sam-explorer.js``) is loaded in headless Debian
chromium from :func:`sam.book.pages.staticexplorer.standalone_page` (the markup of the book's page,
from disk, no book build). One update is what a slider move costs there: read the
values, integrate with the paper's RK4, draw the polar figure on the canvas, rewrite
the readout (``Explorer.update`` of the page), and then read one pixel back from the
canvas, which makes the browser finish drawing before the clock stops. The mu value
alternates between nearby values so that every update is a real recompute. The
budget is 30 ms at t_max = 80 s, dt = 0.001 s (80,000 grid points).

The Python explorer's update (``sam.simulate`` + matplotlib redraw + PNG + readout,
``sam.book.chapters.explorer.Explorer.update`` triggered by setting ``sliders["mu"].value``) is
measured in this process as ``benchmarks/explorer.py`` does; numba's compilation and
the first build of the widgets are excluded.

    python benchmarks/explorer_static.py [--repeat N] [--python-repeat M]

Wall-clock time is what a reader waits for, but on a shared machine it also measures
the other processes: the script therefore prints the load average and the CPU time of
chromium's renderer process per update as well (DevTools ``Performance.getMetrics``,
``ProcessTime``, one update per call, less the cost of an empty call; the metric
ticks in steps of a few ms, so the mean over many updates). Exit status 1
if the mean CPU time of an update exceeds the budget or the page's run disagrees
with ``sam.simulate`` in outcome, t_end or points (the wall-clock verdict is printed);
2 for bad arguments or no chromium.
"""

import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import pytest
from _timing import budget_verdict, machine, repeat_options, spread, timed_cpu

import sam
from sam.book.chapters import explorer as ex
from sam.book.pages import staticexplorer as SE

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from browserkit import CHROMEDRIVER, CHROMIUM, start_chromium  # noqa: E402  (the browser tests' chromium)

BUDGET_MS = 30.0
#: The case: the paper's figure length and step (s).
T_MAX, DT = 80.0, 0.001

_ONE = """
const mu = arguments[0];
const e = window.samExplorer.explorers[0], box = e.specs.find(s => s.name === 'mu').box;
box.value = String(mu);
const t0 = performance.now();
e.update();
e.canvas.getContext('2d').getImageData(0, 0, 1, 1);
return performance.now() - t0;
"""

_BENCH = """
const [repeat, mus] = arguments;
const e = window.samExplorer.explorers[0], box = e.specs.find(s => s.name === 'mu').box;
const ctx = e.canvas.getContext('2d');
const total = [], compute = [];
for (let i = 0; i < repeat; i++) {
  box.value = String(mus[i % mus.length]);
  const t0 = performance.now();
  e.update();
  ctx.getImageData(0, 0, 1, 1);   // the drawing is finished before the clock stops
  total.push(performance.now() - t0);
  const t1 = performance.now();
  window.samExplorer.run(e.values(), e.specs);   // integrate + readout only
  compute.push(performance.now() - t1);
}
const L = window.samExplorer.last;
return {total: total, compute: compute, m: L.m, status: L.status, t_end: L.t_end, values: L.values,
        canvas: [e.canvas.width, e.canvas.height], ratio: window.devicePixelRatio};
"""


def _process_time(driver) -> float:
    """Seconds of CPU the page's renderer process has used (DevTools Performance metrics)."""
    metrics = driver.execute_cdp_cmd("Performance.getMetrics", {})["metrics"]
    return next(m["value"] for m in metrics if m["name"] == "ProcessTime")


def python_update_times(repeat: int, mus):
    """Median wall and CPU time (s) of the Python explorer's update at the same values."""
    sam.simulate(2.0, theta0=1.0, t_max=0.0025, dt=0.001)  # compile (or load numba's cache)
    e = ex.Explorer.from_figure(SE.DEFAULT_FIGURE, t_max=T_MAX, dt=DT)
    wall, cpu = zip(
        *(timed_cpu(lambda i=i: setattr(e.sliders["mu"], "value", mus[i % len(mus)])) for i in range(repeat)),
        strict=True,
    )
    return statistics.median(wall), statistics.median(cpu)


def main(argv=None):
    args = repeat_options(__doc__, argv, repeat=50, baseline_repeat=15, baseline_flag="--python-repeat")
    if not (os.access(CHROMIUM, os.X_OK) and os.access(CHROMEDRIVER, os.X_OK)):
        print(f"error: needs {CHROMIUM} and {CHROMEDRIVER} (apt-get install chromium chromium-driver)", file=sys.stderr)
        return 2

    values = ex.Explorer.from_figure(SE.DEFAULT_FIGURE, t_max=T_MAX, dt=DT).values()
    mus = [round(values["mu"] + 0.001 * k, 6) for k in (1, 2, 3, 4, 5, 6, 7, 8)]
    with tempfile.TemporaryDirectory(prefix="sam-bench-static-") as tmp:
        page = Path(tmp) / "explorer.html"
        page.write_text(SE.standalone_page(values), encoding="utf-8")
        with pytest.MonkeyPatch.context() as mp:  # while it starts, Selenium Manager is offline and barred
            driver = start_chromium(Path(tmp) / "profile", mp)
        try:
            driver.set_window_size(1280, 1000)
            driver.get(page.as_uri())
            deadline = time.monotonic() + 60
            while not driver.execute_script("return window.samExplorer && window.samExplorer.updates"):
                if time.monotonic() > deadline:
                    print("error: the static explorer did not start", file=sys.stderr)
                    return 1
                time.sleep(0.1)
            driver.execute_script(_BENCH, 5, mus)  # warm-up: V8 compiles the hot loop
            got = driver.execute_script(_BENCH, args.repeat, mus)
            # CPU time of the page's renderer process per update (chromium's ProcessTime metric),
            # one update per call: on a shared machine the wall clock also times the others
            driver.execute_cdp_cmd("Performance.enable", {"timeDomain": "threadTicks"})
            cpu, idle = [], []
            for i in range(args.repeat):
                p0 = _process_time(driver)
                driver.execute_script("return 0")
                p1 = _process_time(driver)
                driver.execute_script(_ONE, mus[i % len(mus)])
                p2 = _process_time(driver)
                idle.append(p1 - p0)
                cpu.append(p2 - p1)
            version = driver.capabilities.get("browserVersion", "?")
        finally:
            driver.quit()

    py_wall, py_cpu = python_update_times(args.python_repeat, mus)
    ref = ex.compute(got["values"]).trajectory
    same = (got["status"], got["t_end"], got["m"]) == (ref.status, ref.t_end, len(ref))
    t_js, t_js_compute = statistics.median(got["total"]), statistics.median(got["compute"])
    # minus the cost of an empty call (the measurement's own overhead)
    # (the metric ticks in steps of several ms, so the mean, not the median, of many updates)
    t_cpu = max(0.0, (statistics.fmean(cpu) - statistics.fmean(idle)) * 1e3)
    if os.environ.get("SAM_BENCH_DEBUG"):
        print("cpu samples (ms):", sorted(round(c * 1e3, 2) for c in cpu))
    print(
        f"case: mu near {values['mu']}, theta0 = {values['theta0']:g} deg, t_max = {T_MAX:g} s, dt = {DT:g} s "
        f"({got['m']:,} points)"
    )
    print(f"{machine()}; headless chromium {version}, canvas {got['canvas'][0]} x {got['canvas'][1]} px")
    print(f"static explorer update (integrate + draw + readout, in chromium): {t_js:8.1f} ms  ({spread(got['total'])})")
    print(
        f"  its CPU time (chromium's renderer process):                     {t_cpu:8.1f} ms  (mean of {len(cpu)}, "
        f"less {statistics.fmean(idle) * 1e3:.1f} ms of an empty call)"
    )
    print(f"  of which integrate + readout (wall clock):                      {t_js_compute:8.1f} ms  (median)")
    print(
        f"Python explorer update (sam.simulate + matplotlib + PNG + readout): {py_wall * 1e3:6.1f} ms  "
        f"(median of {args.python_repeat}; CPU {py_cpu * 1e3:.1f} ms)"
    )
    print(f"static / Python: {t_js / (py_wall * 1e3):.2f}   same outcome and t_end as sam.simulate: {same}")
    return budget_verdict(BUDGET_MS, t_js, t_cpu, same, per_ms=1.0, cpu_statistic="mean")


if __name__ == "__main__":
    sys.exit(main())
