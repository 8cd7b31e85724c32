"""Command line: ``python -m sam <command> ...`` (also installed as ``sam``).

Commands register themselves through :data:`COMMANDS`: each entry is a
module exposing ``register(subparsers)``, which adds a sub-parser whose
``func(args)`` returns the exit status. Bad input exits with status 2 and a
one-line message naming the parameter, never a traceback.
"""
from __future__ import annotations

import argparse
import importlib
import math
import sys
import warnings

__all__ = ["main", "COMMANDS", "add_run_arguments", "run_kwargs", "report_run"]

#: Modules that add sub-commands besides ``trajectory`` (imported lazily).
COMMANDS = [
    "sam.sweeps",
    "sam.pulleys",
    "sam.twoswing",
    "sam.classify",
    "sam.periodic",
]


def add_run_arguments(p: argparse.ArgumentParser, *, mu_required: bool = True) -> None:
    """Options shared by every command that integrates (units in the help)."""
    if mu_required:
        p.add_argument("--mu", type=float, required=True, help="mass ratio M/m (> 0)")
    p.add_argument(
        "--theta0", type=float, required=True, help="initial angle from the downward vertical, degrees"
    )
    p.add_argument("--r0", type=float, default=1.0, help="initial length in m (> 0; default 1)")
    p.add_argument("--rdot0", type=float, default=0.0, help="initial radial velocity in m/s (default 0)")
    p.add_argument(
        "--thetadot0", type=float, default=0.0, help="initial angular velocity in degrees/s (default 0)"
    )
    p.add_argument("--g", type=float, default=9.8, help="gravity in m/s^2 (> 0; default 9.8)")
    p.add_argument("--t-max", type=float, default=20.0, help="maximum time in s (> 0; default 20)")
    p.add_argument("--dt", type=float, default=0.001, help="RK4 step in s (0 < dt < t_max; default 0.001)")
    p.add_argument(
        "--threshold",
        type=float,
        default=0.01,
        help="singularity threshold, fraction of r0 in [0, 1) (default 0.01)",
    )


def run_kwargs(args) -> dict:
    """Keyword arguments of ``sam.simulate`` from parsed options (degrees -> radians)."""
    return dict(
        theta0=math.radians(args.theta0),
        r0=args.r0,
        rdot0=args.rdot0,
        thetadot0=math.radians(args.thetadot0),
        g=args.g,
        t_max=args.t_max,
        dt=args.dt,
        threshold=args.threshold,
    )


def report_run(args, run) -> int:
    """Run ``run()`` (returns a trajectory) and report it as Program 1 does.

    Shared by every command that integrates one trajectory: prints the
    warnings raised during the run and the paper's message, writes
    ``--csv`` (always, also for an overflowed run) and ``-o`` (the paper-style
    figure, refused for an overflowed run), then the one-line summary.
    """
    from .figures import paper_figure

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        traj = run()
    for w in caught:
        print(f"Warning: {w.message}", file=sys.stderr)
    print(traj.message)
    if args.csv:
        traj.save_csv(args.csv)
        print(f"data written to {args.csv}")
    if args.output:
        if traj.status == "overflow":
            print("figure not written: the paper does not draw an overflowed trajectory", file=sys.stderr)
        else:
            import matplotlib.pyplot as plt

            fig = paper_figure(traj)
            fig.savefig(args.output)
            plt.close(fig)
            print(f"figure written to {args.output}")
    print(traj.summary())
    return 0


def _cmd_trajectory(args) -> int:
    from . import simulate

    return report_run(args, lambda: simulate(args.mu, **run_kwargs(args)))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m sam",
        description="The swinging Atwood's machine: the seed paper's RK4, figures and sweeps.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    p = sub.add_parser(
        "trajectory",
        help="integrate one trajectory (the paper's Program 1)",
        description="Integrate one trajectory with the paper's RK4 and print the paper's messages. "
        "Angles are in degrees; the figure uses the paper's sign convention.",
    )
    add_run_arguments(p)
    p.add_argument("-o", "--output", metavar="FIG.png", help="write the paper-style polar figure here")
    p.add_argument("--csv", metavar="DATA.csv", help="write t, r, rdot, theta (rad), thetadot (rad/s) here")
    p.set_defaults(func=_cmd_trajectory)
    for name in COMMANDS:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue
        mod.register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:
        print(f"{parser.prog} {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
