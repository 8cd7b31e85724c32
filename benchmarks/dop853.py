"""Speed of the compiled DOP853 against scipy's DOP853, in one run.

Baseline: ``sam.simulate_reference(..., engine="scipy")``, i.e.
``scipy.integrate.solve_ivp(method="DOP853")`` driving the compiled
right-hand side, with dense output on the grid and the threshold event,
measured here, now. Contenders: the same call with ``engine="compiled"``
(``sam.core.dop853``, numba; the grid samples are kept) and
``sam.core.integrate.reference_summary`` (the same run keeping only status,
exit time and the range of r, as a sweep does). The compile time is measured
in a fresh cache directory and reported separately.

Cases: the paper's mu = 2.394, theta0 = 90 deg figure (regular, 80 s) and the
chaotic mu = 8.9, theta0 = -90 deg (singular at about 33 s), both at
rtol = atol = 1e-12 on the 1-ms grid. The two engines must agree (status,
event time within 1e-9 s).

    python benchmarks/dop853.py [--repeat N]
"""

import math
import os
import statistics
import sys
import tempfile

os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="sam-bench-numba-")  # true compile time

import numpy as np  # noqa: E402
from _timing import BASELINE, interleaved, repeat_options, timed, verdict  # noqa: E402

import sam  # noqa: E402
from sam.core.integrate import reference_summary  # noqa: E402

CASES = ((2.394, 90.0), (8.9, -90.0))
T_MAX, TOL, DT = 80.0, 1e-12, 0.001


def main(argv=None):
    args = repeat_options(__doc__, argv, repeat=20, baseline_repeat=3)
    # triggers compilation
    _, compile_s = timed(lambda: sam.simulate_reference(2.394, theta0=math.pi / 2, t_max=0.0035, engine="compiled"))

    ok = True
    for mu, theta0_deg in CASES:
        kw = dict(theta0=math.radians(theta0_deg), t_max=T_MAX, rtol=TOL, atol=TOL, dt=DT)
        # Interleave them so that other load on the machine hits all alike.
        sam.simulate_reference(mu, engine="compiled", **kw)  # warm: first-call costs out of the timings
        reference_summary(mu, **kw)
        times, last = interleaved(
            {
                "grid": lambda mu=mu, kw=kw: sam.simulate_reference(mu, engine="compiled", **kw),
                "summary": lambda mu=mu, kw=kw: reference_summary(mu, **kw),
            },
            lambda mu=mu, kw=kw: sam.simulate_reference(mu, engine="scipy", **kw),
            args.repeat,
            args.baseline_repeat,
        )
        slow, grid, summ = times[BASELINE], times["grid"], times["summary"]
        ours, s, ref = last["grid"], last["summary"], last[BASELINE]
        n = min(len(ours), len(ref))
        dmax = float(np.max(np.abs(ours.state[:, :n] - ref.state[:, :n])))
        agree = ours.status == ref.status == s.status and abs(ours.t_end - ref.t_end) <= 1e-9 and len(ours) == len(ref)
        ok = ok and agree
        print(
            f"case: mu={mu}, theta0={theta0_deg:g} deg, t_max={T_MAX:g} s, rtol=atol={TOL:g}, dt={DT:g} s: "
            f"{ours.status} at t_end={ours.t_end:.9f} s, {s.steps:,} steps ({s.rejected} rejected), "
            f"{s.nfev:,} evaluations of f"
        )
        for label, pick in (("best", min), ("median", statistics.median)):
            t_slow, t_grid, t_sum = pick(slow), pick(grid), pick(summ)
            print(f"  [{label} of {len(slow)} / {len(grid)} runs]")
            print(f"    scipy DOP853 (baseline):           {t_slow * 1e3:8.1f} ms per orbit")
            print(
                f"    compiled DOP853, on the grid:      {t_grid * 1e3:8.2f} ms per orbit   "
                f"speed-up {t_slow / t_grid:5.0f}x"
            )
            print(
                f"    compiled DOP853, summary only:     {t_sum * 1e3:8.2f} ms per orbit   "
                f"speed-up {t_slow / t_sum:5.0f}x"
            )
        print(
            f"  agreement: same status {ours.status == ref.status}, |t_end difference| = "
            f"{abs(ours.t_end - ref.t_end):.2e} s, max state difference over the run = {dmax:.2e}"
            + (" (a chaotic orbit: round-off grows past its predictability horizon)" if dmax > 1e-6 else "")
        )
    print(f"load average (1 min) at the end: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    return verdict(compile_s, "engines agree", ok)


if __name__ == "__main__":
    sys.exit(main())
