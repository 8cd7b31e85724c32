"""The figure-drift gate: the build's figures against committed baselines.

``make test`` builds the book and then runs this gate (``tests/test_drift.py``);
it is also a command::

    python -m sam book gate [--generated DIR] [--baselines DIR] [--report DIR]
    python -m sam book gate --regenerate [--baselines DIR]   # = make baselines

The gate must fail on real drift and only on real drift: a build on another
machine (another CPU, compiler or libm), whose arithmetic differs from the
baseline machine's by round-off only, must pass. So it compares only what
round-off cannot change, and it measures what that is when the baselines are
made, with an ensemble of round-off perturbations.

What is read
------------
What the executed figure notebooks left in ``book/generated/``
(:func:`sam.book.gate.artifacts.write_artifacts`: ``<id>.npz`` with the whole run, its
parameters and its render span, and ``<id>.drift.png``, a text-free render of
the run *up to its predictability horizon*) and the claims ledger
``ledger.json``, never a recomputation, so a notebook that drifts from ``sam``
is caught too. For every entry of the catalogue ``book/figures.yml`` it
compares with ``tests/baselines/`` (``manifest.json``, ``<id>.npz``,
``<id>.png``, ``ledger.json``).

Two horizons
------------
* The **predictability horizon** (:func:`horizon_between`): the first grid
  time at which the run at ``dt`` and the same run at ``dt/2`` differ by more
  than :data:`HORIZON_TOL` = 1e-6 in ``r`` (m) or ``theta`` (rad); the whole
  run when they never do. The drift render draws the run up to it, rounded
  down to a multiple of :data:`RENDER_QUANTUM` = 0.1 s (:func:`render_index`;
  the build computes it, with its own arithmetic, from one more run at
  ``dt/2``).
* The **robust span** (:func:`robust_span`): up to where every member of the
  round-off ensemble stays within :data:`SPAN_FRACTION` x :data:`ARRAY_ATOL`
  = 1e-8 of the baseline in ``r`` and ``theta``. For a regular orbit it is
  the whole run even where dt and dt/2 disagree (the truncation error grows,
  the round-off does not); for a chaotic one it ends where round-off has
  grown to 1e-8 (paper-mu8.9: 24.4 s of 80 s). The margin is 100x because
  round-off on another machine is not bounded by the ensemble's: the build
  with the update's sum reordered differs from the baseline by 2.8 times the
  ensemble's largest difference at the end of paper-mu8.6's 1e-7 span.

The round-off ensemble
----------------------
:data:`ENSEMBLE`, run by :func:`run_member` when the baselines are made: one
ulp added to each initial coordinate (four members), every step's update
summed in the reverse order, and a pseudo-random -1/0/+1 ulp added to every
coordinate after every step (two seeds). Each member is integrated at ``dt``
and ``dt/2``, written and rendered like a build, and compared with the
baseline like a build. A check is **robust** for a figure when every member
stays within :data:`ROBUST_FRACTION` = 0.1 of its tolerance; the manifest
stores per figure and per check ``robust``, ``spread`` (the largest member
difference) and ``tol``.

What is compared
----------------
* **parameters** (always): the run parameters in the build's npz must equal
  the baseline's and the catalogue's (relative 1e-12).
* **arrays**: ``r`` and ``theta`` at the stored sample points (every point, or
  an evenly strided subset of at most :data:`MAX_SAMPLES`) up to the robust
  span, absolute tolerance :data:`ARRAY_ATOL` = 1e-6: before the
  predictability horizon this is the data to tolerance; after it, the part
  round-off leaves unchanged (by the ensemble, with a 100x margin).
* **invariants of the whole run**: ``status`` exactly; ``t_end`` within
  ``dt/2``; ``r_min``, ``r_max`` within ``1e-6 * max(r0, r_max)``; ``E0``
  within relative 1e-12; the relative energy drift up to the robust span
  (``energy_drift_span``), over the whole run (``energy_drift``) and at its
  end (``energy_final``) within :func:`energy_tolerance`: 1 % of the
  baseline's drift plus ``steps * eps`` (the energy error of a regular orbit
  is itself round-off, so a relative tolerance alone is wrong).
* **render span** (``drift_render_index``) exactly, and **pixels**: RMS
  difference (0-255 scale) of the drift render, tolerance
  :data:`PIXEL_RMS_TOL` = 0.05. Round-off leaves the render of the
  predictable span byte-identical (every member of every figure), while a
  change of style, sign, zero location, colour, a 1 % change of the line
  width (RMS 0.08 to 0.6) or of the orbit before the horizon changes it.

A robust check is compared with its tolerance. A check that is not robust
(in the present catalogue: paper-mu8.9's status, t_end, r range and
whole-run energy; paper-mu8.6's r_min) is compared only through what holds
whatever the round-off: ``status`` not at all when the members disagree;
``t_end`` between the robust span and the end of the grid; ``r_min`` in
``(0, min r over the robust span]``; ``r_max`` from ``max r over the robust
span`` to the energy bound ``E0 (1 + D) / (g (mu - 1))`` with ``D`` =
:data:`ENERGY_ENVELOPE` x the largest energy drift of the ensemble; the
energy drift between the robust span's and ``D``.

* **ledger**: every claim's ``verdict`` exactly; every number in its
  ``measured`` (nested dicts/lists are flattened) within relative
  :data:`LEDGER_RTOL` = 1e-6 (+ :data:`LEDGER_ATOL` = 1e-12); strings and
  booleans exactly; claims added or removed are failures. Once the baselines
  hold a ledger, a build without ``ledger.json`` fails; a build whose ledger
  is not in the baselines fails too (it would be ungated). (The ensemble does
  not cover the ledger.)

On failure the gate prints one line per failure naming the figure, what
differs and by how much, and **whether round-off could explain it**, from
the stored ensemble (for a robust check: the largest difference the
perturbations made and how many times smaller it is; for a physics check:
that no round-off breaks it); it writes the expected, actual and diff images
of every failed figure and a ``report.txt`` into the report folder (default
``_build/drift-report/``), whose path it prints. Library versions (numpy,
numba, matplotlib) other than the baselines' are reported as warnings. Exit
status: 0 pass, 1 drift, 2 bad input (also baselines of an older format).

The gate deletes only what it wrote. The report folder's marker
:data:`REPORT_MARKER` lists the report's files; a later run replaces (or, after
a pass, removes) those and nothing else, and a non-empty folder without the
marker, or with a file the marker does not list, is refused with one line
(exit 2) before any work. A report is written in a temporary folder beside the
old one and swapped in whole (:func:`sam.core.atomicio.replace_dir`).
``--generated`` and ``--baselines`` must be two separate folders.

Regenerating the baselines
--------------------------
``make baselines`` (``python -m sam book gate --regenerate``, after ``make
book``) rewrites ``tests/baselines/`` from the current build: it checks that
the build's parameters are the catalogue's and that its renders are what
this checkout draws from them, measures each figure's horizon, runs the
ensemble (about a minute for the catalogue), and stores downsampled arrays
(``np.savez_compressed``), the renders, the invariants, the robustness of
every check and the ledger. Use it only after an *intended* change (a
catalogue edit, a deliberate change of the integrator or of the figure
layer, a new ledger claim), and review the diff of ``tests/baselines/``
(``git diff --stat tests/baselines``, the manifest's numbers, the images)
before committing it: regenerating to silence the gate defeats it. It owns
only the files its ``manifest.json`` lists (the manifest, each figure's npz
and png, the ledger): a folder holding anything else is refused with one line
before any work. The new set is made in a temporary folder beside the old one,
validated (complete, and the build it was made from passes it) and swapped in
whole, so a failure, a stale build or a full disk leaves the old set untouched. A failure
whose report says round-off cannot explain it is drift, not a new machine.
"""
from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from sam.core import atomicio, runspec
from sam.book.catalogue import CATALOGUE_PATH, REPO_ROOT, load_catalogue
from sam.core.model import accel_yp
from sam.core.rk4 import first_length, rk4_loop

__all__ = [
    "HORIZON_TOL",
    "ARRAY_ATOL",
    "PIXEL_RMS_TOL",
    "LEDGER_RTOL",
    "LEDGER_ATOL",
    "MAX_SAMPLES",
    "GENERATED_DIR",
    "BASELINE_DIR",
    "REPORT_DIR",
    "REPORT_MARKER",
    "PARAM_KEYS",
    "Failure",
    "GateResult",
    "Horizon",
    "ENSEMBLE",
    "ROBUST_FRACTION",
    "SPAN_FRACTION",
    "ENERGY_EPS",
    "horizon_between",
    "predictability_horizon",
    "render_index",
    "robust_span",
    "run_member",
    "energy_tolerance",
    "invariants",
    "entry_params",
    "compare_run",
    "compare_ledger",
    "check",
    "build_present",
    "missing_outputs",
    "regenerate",
    "main",
]

#: The predictability horizon: first time runs at dt and dt/2 differ by more than this (m, rad).
HORIZON_TOL = 1e-6
#: Absolute tolerance of r (m) and theta (rad) up to the horizon.
ARRAY_ATOL = 1e-6
#: RMS tolerance of the drift render (0-255 scale). Round-off leaves the render
#: of the predictable span byte-identical (measured: RMS 0 for every figure and
#: perturbation); a 1 % wider line changes it by RMS 0.08 to 0.6.
PIXEL_RMS_TOL = 0.05
#: Ledger numbers: relative and absolute tolerance.
LEDGER_RTOL = 1e-6
LEDGER_ATOL = 1e-12
#: The drift render draws up to the predictability horizon rounded down to a multiple of this (s).
RENDER_QUANTUM = 0.1
#: At most this many stored sample points per figure (plus the last point of the span).
MAX_SAMPLES = 2000
#: Relative tolerance of the parameter comparison.
PARAM_RTOL = 1e-12
#: Invariant tolerances (see the module docstring).
R_RANGE_RTOL = 1e-6
E0_RTOL = 1e-12
DRIFT_RTOL = 1e-2
#: Round-off floor of a relative energy error, per step: the energy tolerance
#: is at least ``steps * ENERGY_EPS`` (one ulp of relative error per step).
ENERGY_EPS = float(np.finfo(float).eps)
#: A check is robust when every round-off perturbation stays within this fraction of its tolerance.
ROBUST_FRACTION = 0.1
#: The arrays are compared up to where every round-off perturbation stays within this fraction of ARRAY_ATOL.
SPAN_FRACTION = 0.01
#: Non-robust energy errors may be up to this many times the ensemble's largest.
ENERGY_ENVELOPE = 10.0

GENERATED_DIR = REPO_ROOT / "book" / "generated"
BASELINE_DIR = REPO_ROOT / "tests" / "baselines"
REPORT_DIR = REPO_ROOT / "_build" / "drift-report"
#: :data:`sam.book.ledger.claims.LEDGER_FILE`, written again so that the gate does not import the ledger's
#: analyses (a test checks the two agree).
LEDGER_NAME = "ledger.json"
MANIFEST_NAME = "manifest.json"
#: The drift report's record of the files it wrote (JSON ``{"kind", "files"}``): the only files a
#: later run deletes from the report folder.
REPORT_MARKER = ".sam-drift-report.json"
_REPORT_KIND = "sam.book.gate.drift report"
FORMAT = 2

#: The run parameters stored in a build npz (SI units, radians) and compared,
#: in the order of the run's dataclasses (:data:`sam.core.runspec.SI_ORDER`).
PARAM_KEYS = runspec.SI_ORDER


# --------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Failure:
    """One thing that differs.

    Attributes
    ----------
    figure_id : str
        The catalogue id, or ``"ledger"`` / ``"baselines"``.
    check : str
        ``missing``, ``parameters``, ``grid``, ``arrays``, ``status``,
        ``t_end``, ``r_min``, ``r_max``, ``energy0``, ``energy_drift``,
        ``energy_final``, ``pixels``, ``baseline``, ``verdict``, ``measured``,
        ``claims``.
    message : str
        What differs and by how much.
    """

    figure_id: str
    check: str
    message: str

    def __str__(self) -> str:
        return f"{self.figure_id}: {self.check}: {self.message}"


@dataclass(frozen=True)
class GateResult:
    """Outcome of :func:`check`.

    Attributes
    ----------
    failures : tuple of Failure
    figures : tuple of str
        The figure ids checked.
    ledger_checked : bool
    report_dir : Path or None
        Where the images and ``report.txt`` of the failures were written.
    seconds : float
        Wall time of the check.
    warnings : tuple of str
        What does not fail but a reviewer should know: the libraries differ
        from the ones the baselines were made with.
    """

    failures: tuple
    figures: tuple
    ledger_checked: bool
    report_dir: Path | None
    seconds: float
    warnings: tuple = ()

    @property
    def ok(self) -> bool:
        return not self.failures

    def failed_figures(self) -> set:
        return {f.figure_id for f in self.failures}

    def summary(self) -> str:
        head = (
            f"drift gate: {len(self.figures)} figures, ledger "
            f"{'compared' if self.ledger_checked else 'not compared'}, "
            f"{self.seconds:.2f} s: "
        )
        warn = [f"  warning: {w}" for w in self.warnings]
        if self.ok:
            return "\n".join([head + "PASS" + (f" ({len(self.warnings)} warnings)" if warn else "")] + warn)
        lines = [head + f"FAIL ({len(self.failures)} differences)"] + warn
        lines += [f"  {f}" for f in self.failures]
        if self.report_dir is not None:
            lines.append(f"drift report (expected/actual/diff images): {self.report_dir}")
        lines.append(
            "If the change is intended, run `make baselines` and review the diff of tests/baselines/."
        )
        return "\n".join(lines)


@dataclass(frozen=True)
class Horizon:
    """The predictability horizon of a figure.

    Attributes
    ----------
    time : float
        First grid time at which the runs at ``dt`` and ``dt/2`` differ by
        more than ``tol`` in ``r`` (m) or ``theta`` (rad); the last common
        grid time when they never do (``full``).
    index : int
        Grid index of ``time`` in the run at ``dt``.
    full : bool
        True when the two runs agree over their whole common span.
    tol : float
    half_status, half_t_end
        Outcome of the run at ``dt/2``.
    """

    time: float
    index: int
    full: bool
    tol: float
    half_status: str
    half_t_end: float


# --------------------------------------------------------------------------
# measurements
# --------------------------------------------------------------------------
def entry_params(entry) -> dict:
    """The run parameters of a catalogue entry as stored in a build npz (SI, radians), with its model's extra
    parameters (the damped SAM's ``gamma``; none for the SAM)."""
    return {"mu": float(entry.mu), **{k: float(v) for k, v in entry.simulate_kwargs().items()},
            **{k: float(v) for k, v in getattr(entry, "extra", ())}}


def horizon_between(full, half, tol: float = HORIZON_TOL) -> Horizon:
    """The predictability horizon of a run, from the same run at half the step.

    Parameters
    ----------
    full, half : sam.Trajectory
        The run at ``dt`` and the same run at ``dt/2``.
    tol : float
        Divergence threshold in m (``r``) and rad (``theta``), ``> 0``.

    Returns
    -------
    Horizon
        The first grid point of ``full`` where ``r`` or ``theta`` differ from
        ``half`` (at every second point) by more than ``tol``; the last common
        point when they never do (``full=True``).
    """
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a finite number > 0 (got {tol!r})")
    n = min(len(full.t), (len(half.t) + 1) // 2)
    if n < 1:
        raise ValueError("full and half must hold at least one grid point")
    d = np.maximum(np.abs(full.r[:n] - half.r[: 2 * n : 2]), np.abs(full.theta[:n] - half.theta[: 2 * n : 2]))
    bad = ~(d <= tol)  # NaN counts as a divergence
    index, whole = (int(np.argmax(bad)), False) if bad.any() else (n - 1, True)
    return Horizon(float(full.t[index]), index, whole, float(tol), str(half.status), float(half.t_end))


def predictability_horizon(entry, tol: float = HORIZON_TOL) -> Horizon:
    """Measure the predictability horizon of a catalogue entry with ``sam.simulate``.

    Parameters
    ----------
    entry : sam.book.catalogue.FigureEntry
    tol : float
        Divergence threshold in m (``r``) and rad (``theta``), ``> 0``.

    Returns
    -------
    Horizon
        See :func:`horizon_between`.
    """
    from sam.core.models import simulate_model

    kw, model, extra = entry.simulate_kwargs(), getattr(entry, "model", "sam"), dict(getattr(entry, "extra", ()))
    return horizon_between(simulate_model(model, entry.mu, extra, **kw),
                           simulate_model(model, entry.mu, extra, **{**kw, "dt": kw["dt"] / 2}), tol)


def render_index(horizon: Horizon, dt: float) -> int:
    """The last grid point the drift render draws: the horizon, rounded down to :data:`RENDER_QUANTUM`.

    The whole run when the horizon is (``horizon.full``); otherwise the
    horizon's index rounded down to a multiple of ``RENDER_QUANTUM / dt``
    steps (the index itself when that is 0), so that a round-off change of the
    horizon by a few steps does not change what is drawn.
    """
    if horizon.full:
        return horizon.index
    q = max(1, int(round(RENDER_QUANTUM / dt)))
    return (horizon.index // q) * q or horizon.index


def invariants(data: dict, span: int | None = None) -> dict:
    """The whole-run invariants, and the same up to grid point ``span``.

    Parameters
    ----------
    data : dict
        A build npz's content (``t, r, rdot, theta, thetadot, status, t_end,
        mu, g, t_max, dt``).
    span : int, optional
        Last grid point of the robust span (default: the whole run).

    Returns
    -------
    dict
        ``status, t_end, n_points, n_grid, r_min, r_max, energy0,
        energy_drift, energy_final`` (relative energy errors: max and at the
        last point) and ``r_min_span, r_max_span, energy_drift_span`` over the
        points ``0..span``.
    """
    from sam.core.model import energy
    from sam.core.params import SAMParams

    state = np.vstack([np.asarray(data[k], dtype=float) for k in ("r", "rdot", "theta", "thetadot")])
    e = energy(state, SAMParams(float(data["mu"]), float(data["g"])))
    e0 = float(e[0])
    scale = abs(e0) if e0 != 0 else 1.0
    r = np.asarray(data["r"], dtype=float)
    k = len(r) if span is None else min(int(span) + 1, len(r))
    return {
        "status": str(data["status"]),
        "t_end": float(data["t_end"]),
        "n_points": int(len(data["t"])),
        "n_grid": int(float(data["t_max"]) / float(data["dt"])),
        "r_min": float(np.min(r)),
        "r_max": float(np.max(r)),
        "energy0": e0,
        "energy_drift": float(np.max(np.abs(e - e0)) / scale),
        "energy_final": float((e[-1] - e0) / scale),
        "r_min_span": float(np.min(r[:k])),
        "r_max_span": float(np.max(r[:k])),
        "energy_drift_span": float(np.max(np.abs(e[:k] - e0)) / scale),
    }


def _sample_indices(horizon_index: int) -> np.ndarray:
    stride = max(1, math.ceil((horizon_index + 1) / MAX_SAMPLES))
    idx = np.arange(0, horizon_index + 1, stride)
    if idx[-1] != horizon_index:
        idx = np.append(idx, horizon_index)
    return idx.astype(np.int64)


def _load_npz(path: Path) -> dict:
    """The arrays of the npz at ``path``; ``ValueError`` naming it when it cannot be read (truncated,
    not a zip, a member cut short), never the zip or numpy library's traceback."""
    import zipfile

    out = {}
    try:
        with np.load(path, allow_pickle=False) as z:
            for k in z.files:
                v = z[k]  # each z[k] reads and parses the member again: once only
                out[k] = v.item() if v.ndim == 0 else v
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
        if isinstance(exc, FileNotFoundError):
            raise
        raise ValueError(f"{path}: cannot be read as an npz ({type(exc).__name__}: {' '.join(str(exc).split())[:120]})") from None
    return out


# --------------------------------------------------------------------------
# the round-off ensemble
# --------------------------------------------------------------------------
#: The round-off perturbations measured at baseline time: (name, kind, argument).
#: ``ulp``: one unit in the last place added to initial coordinate ``argument``
#: (r0, rdot0, theta0, thetadot0; a zero coordinate gets the ulp of its natural
#: scale, r0, sqrt(g r0), 1 rad, sqrt(g / r0)); ``reverse``: every step's
#: update summed in the reverse order; ``noise``: after every step each
#: coordinate moved by -1, 0 or +1 ulp, pseudo-randomly (seed ``argument``).
ENSEMBLE = (
    ("r0 + 1 ulp", "ulp", 0),
    ("rdot0 + 1 ulp", "ulp", 1),
    ("theta0 + 1 ulp", "ulp", 2),
    ("thetadot0 + 1 ulp", "ulp", 3),
    ("update summed in reverse order", "reverse", 0),
    ("1-ulp noise every step, seed 1", "noise", 1),
    ("1-ulp noise every step, seed 2", "noise", 2),
)


@numba.njit(cache=True, error_model="numpy")
def _rk4_member(y0, p, dt, n, stops, reverse, seed):
    """The loop of :func:`sam.core.integrate.simulate` (:func:`sam.core.rk4.rk4_loop` on :func:`sam.core.model.accel`)
    with a round-off perturbation.

    ``reverse``: every update summed in reverse order (:func:`sam.core.rk4.rk4_update`);
    ``seed > 0``: after every step move each coordinate by -1, 0 or +1 ulp
    (numba's Mersenne twister, seeded). With ``reverse = False, seed = 0`` it
    is ``simulate`` bit for bit. Returns ``(states[4, n], m, code)``.
    """
    return rk4_loop(accel_yp, first_length, y0, p, dt, n, stops, reverse, seed)


@numba.njit(error_model="numpy")
def _rk4_member_any(f, lengths, y0, p, dt, n, stops, reverse, seed):
    """:func:`_rk4_member` of any model (its ``f`` and ``lengths``, :class:`sam.core.models.Model`): the loop of
    the model's own kernel with the same perturbation (compiled once per process: numba caches no function that
    takes a function)."""
    return rk4_loop(f, lengths, y0, p, dt, n, stops, reverse, seed)


def _ulp_up(x: float, scale: float) -> float:
    return float(np.nextafter(x, math.inf)) if x != 0 else float(np.spacing(abs(scale)))


def run_member(params: dict, member: int, *, dt: float | None = None, model="sam"):
    """One member of the round-off ensemble, as a trajectory of ``model`` (a :class:`sam.Trajectory` for the SAM).

    Parameters
    ----------
    params : dict
        Run parameters as :func:`entry_params` gives them (SI units, radians).
    member : int
        Index into :data:`ENSEMBLE`, ``0 <= member < len(ENSEMBLE)``; ``-1``
        is the unperturbed run (``sam.simulate`` bit for bit).
    dt : float, optional
        Step in s instead of ``params["dt"]`` (the same perturbation at
        ``dt/2`` gives the member's own predictability horizon).
    model : str or sam.core.models.Model, default "sam"
        The model whose RK4 loop runs (a name of :data:`sam.core.models.MU_MODELS`); ``params`` then also
        holds its extra parameters (:func:`entry_params`). The SAM's is the cached :func:`_rk4_member`.

    Returns
    -------
    trajectory of the model (``sam.Trajectory`` for the SAM)
    """
    from sam.core.integrate import STATUS_CODES, build_run
    from sam.core.models import get_model
    from sam.core.trajectory import Trajectory

    the_model = get_model(model)

    if not (isinstance(member, int) and -1 <= member < len(ENSEMBLE)):
        raise ValueError(f"member must be an int in [-1, {len(ENSEMBLE) - 1}] (got {member!r})")
    kind, arg = ("none", 0) if member < 0 else ENSEMBLE[member][1:]
    p = dict(params)
    if dt is not None:
        p["dt"] = float(dt)
    sam_params, initial, config = build_run(
        p["mu"], p["theta0"], p["r0"], p["rdot0"], p["thetadot0"], p["g"], p["t_max"], p["dt"], p["threshold"]
    )
    y = list(initial.as_tuple())
    if kind == "ulp":
        scales = (initial.r0, math.sqrt(sam_params.g * initial.r0), 1.0, math.sqrt(sam_params.g / initial.r0))
        y[arg] = _ulp_up(y[arg], scales[arg])
    n = config.n_points
    perturbation = (kind == "reverse", arg if kind == "noise" else 0)
    if the_model.name == "sam":
        out, m, code = _rk4_member(tuple(y), (sam_params.mu, sam_params.g), config.dt, n,
                                   (config.threshold * initial.r0,), *perturbation)
        model_params, traj_class, method = sam_params, Trajectory, {}
    else:
        model_params = the_model.params(sam_params.mu, sam_params.g, **{k: p[k] for k, _ in the_model.extra if k in p})
        out, m, code = _rk4_member_any(the_model.f, the_model.lengths, tuple(y), the_model.pack(model_params),
                                       config.dt, n, the_model.stops(initial, config), *perturbation)
        traj_class, method = the_model.trajectory, {"method": the_model.method}
    if m < n:
        out = out[:, :m].copy()
    return traj_class(
        np.arange(m) * config.dt, *out,
        status=STATUS_CODES[code], t_end=(m - 1) * config.dt, params=model_params, initial=initial, config=config,
        **method,
    )


# --------------------------------------------------------------------------
# comparisons
# --------------------------------------------------------------------------
def _close(a: float, b: float, rtol: float, atol: float = 0.0) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return abs(a - b) <= atol + rtol * abs(b)


def _fmt(x) -> str:
    return f"{x:.6g}" if isinstance(x, float) else repr(x)


def _compare_params(fid: str, actual: dict, expected: dict, what: str) -> list:
    diffs = []
    # the run parameters, then a model's extra ones the expected side names (the damped SAM's gamma)
    for k in tuple(PARAM_KEYS) + tuple(k for k in expected if k not in PARAM_KEYS):
        if k not in actual:
            diffs.append(f"{k} missing")
        elif not _close(float(actual[k]), float(expected[k]), PARAM_RTOL):
            diffs.append(f"{k} = {float(actual[k])!r} ({what} {float(expected[k])!r})")
    if diffs:
        return [Failure(fid, "parameters", f"the build's run parameters differ from the {what}: " + ", ".join(diffs))]
    return []


def _measure_arrays(fid: str, data: dict, base: dict, meta: dict):
    """``(structural failures, measures)`` of the arrays up to the robust span."""
    out, measures = [], []
    t = np.asarray(data["t"], dtype=float)
    idx = np.asarray(base["index"])
    tb = np.asarray(base["t"], dtype=float)
    span_t = meta["span"]["time"]
    inside = idx < len(t)
    same_grid = float(data.get("dt", math.nan)) == meta["params"]["dt"] and np.array_equal(t[idx[inside]], tb[inside])
    common = None
    if not same_grid:
        # compare at the baseline times that are also grid times of the build
        # (e.g. every other one when dt doubled); interpolate only if there are none
        common = np.isin(tb, t)
        how = f"values compared at the {int(common.sum())} common grid times" if common.sum() >= 2 else "values compared by linear interpolation"
        if common.sum() < 2:
            common = None
        out.append(
            Failure(
                fid,
                "grid",
                f"the time grid differs from the baseline (dt = {_fmt(float(data.get('dt', math.nan)))} s, "
                f"baseline {_fmt(meta['params']['dt'])} s, {len(t)} points, baseline {meta['invariants']['n_points']}); {how}",
            )
        )
    tol = meta["tolerances"]["array_atol"]
    for name, unit in (("r", "m"), ("theta", "rad")):
        y = np.asarray(data[name], dtype=float)
        if same_grid:
            keep = idx < len(y)
            ya, yb, tt = y[idx[keep]], np.asarray(base[name])[keep], tb[keep]
        elif common is not None:
            pos = np.searchsorted(t, tb[common])
            ya, yb, tt = y[pos], np.asarray(base[name])[common], tb[common]
        else:
            keep = tb <= t[-1]
            ya, yb, tt = np.interp(tb[keep], t, y), np.asarray(base[name])[keep], tb[keep]
        if len(tt) == 0:
            continue
        d = np.abs(ya - yb)
        bad = ~(d <= tol)
        dev = math.inf if np.isnan(d).any() else float(d.max())
        k = int(np.argmax(bad)) if bad.any() else 0
        measures.append(
            (
                "arrays",
                dev,
                tol,
                f"{name} differs from the baseline by up to {np.nanmax(d):.3g} {unit} "
                f"(tolerance {tol:g}) before t = {span_t:.3f} s, where round-off leaves it unchanged; "
                f"first beyond tolerance at t = {tt[k]:.4f} s",
            )
        )
    if t[-1] < tb[-1] - 0.5 * meta["params"]["dt"]:
        measures.append(
            (
                "arrays",
                math.inf,
                tol,
                f"the build's run ends at t = {t[-1]:.4f} s, before t = {span_t:.3f} s up to which the baseline's "
                f"arrays are compared (the baseline reaches it)",
            )
        )
    return out, measures


def _measure_invariants(data: dict, meta: dict) -> list:
    """Measures ``(check, deviation, tolerance, message)`` of the whole-run invariants."""
    inv, base = invariants(data, meta["span"]["index"]), meta["invariants"]
    dt = meta["params"]["dt"]
    out = [("status", 0.0 if inv["status"] == base["status"] else 1.0, 0.5,
            f"status {inv['status']!r} (baseline {base['status']!r})")]
    d = abs(inv["t_end"] - base["t_end"])
    out.append(("t_end", d, 0.5 * dt,
                f"t_end = {inv['t_end']:.4f} s (baseline {base['t_end']:.4f} s, |diff| = {d:.3g} s > dt/2 = {0.5 * dt:g} s)"))
    rscale = max(meta["params"]["r0"], base["r_max"])
    for k in ("r_min", "r_max"):
        d = abs(inv[k] - base[k])
        tol = R_RANGE_RTOL * rscale
        out.append((k, d, tol, f"{k} = {inv[k]:.7g} m (baseline {base[k]:.7g} m, |diff| = {d:.3g} m > {tol:.3g} m)"))
    d = abs(inv["energy0"] - base["energy0"]) / max(abs(base["energy0"]), 1e-300)
    out.append(("energy0", d, E0_RTOL,
                f"initial energy {inv['energy0']:.12g} J/kg (baseline {base['energy0']:.12g} J/kg, rel diff {d:.3g} > {E0_RTOL:g})"))
    n_span = meta["span"]["index"]
    for k, ref, n, what in (
        ("energy_drift_span", "energy_drift_span", n_span, f"relative energy drift up to t = {meta['span']['time']:.3f} s"),
        ("energy_drift", "energy_drift", base["n_points"] - 1, "relative energy drift"),
        ("energy_final", "energy_drift", base["n_points"] - 1, "final relative energy error"),
    ):
        tol = energy_tolerance(base[ref], n)
        d = abs(inv[k] - base[k])
        out.append((k, d, tol, f"{what} {inv[k]:.4g} (baseline {base[k]:.4g}, |diff| = {d:.3g} > {tol:.3g})"))
    return out


def energy_tolerance(drift: float, steps: int) -> float:
    """Tolerance of a relative energy error: :data:`DRIFT_RTOL` of the baseline's drift, at least round-off.

    ``DRIFT_RTOL * |drift| + steps * ENERGY_EPS``: the energy error of a
    regular orbit is itself round-off (a few ulps per step at most), so a
    relative tolerance on it alone would fail on another machine.
    """
    return DRIFT_RTOL * abs(drift) + max(int(steps), 1) * ENERGY_EPS


def _pixel_rms(expected: Path, actual: Path, workdir: Path):
    """RMS of two PNGs via ``compare_images`` (0 when identical), and the diff image path."""
    from matplotlib.testing.compare import compare_images
    from matplotlib.testing.exceptions import ImageComparisonFailure

    workdir.mkdir(parents=True, exist_ok=True)
    e, a = workdir / "expected.png", workdir / "actual.png"
    atomicio.copy_file(expected, e)
    atomicio.copy_file(actual, a)
    try:
        res = compare_images(str(e), str(a), tol=0, in_decorator=True)
    except ImageComparisonFailure as exc:  # e.g. different image sizes
        return math.inf, None, str(exc).splitlines()[0]
    if res is None:
        return 0.0, None, ""
    return float(res["rms"]), Path(res["diff"]), ""


def _measure_run(fid: str, data: dict, png: Path | None, meta: dict, baseline_dir: Path, workdir: Path):
    """``(structural failures, measures)`` of one figure's build outputs against its baseline."""
    out = []
    if str(data.get("figure_id", fid)) != fid:
        out.append(Failure(fid, "parameters", f"the npz is labelled figure_id {data.get('figure_id')!r}"))
    base = _load_npz(baseline_dir / f"{fid}.npz")
    fails, measures = _measure_arrays(fid, data, base, meta)
    out += fails
    measures += _measure_invariants(data, meta)
    if "drift_render_index" not in data:
        out.append(Failure(fid, "missing", "the npz does not say how far its render draws (drift_render_index): "
                                           "a build older than the baselines; rebuild the book"))
    else:
        ri, rb = int(data["drift_render_index"]), meta["render"]["index"]
        dt = meta["params"]["dt"]
        measures.append(("render_span", float(abs(ri - rb)), 0.5,
                         f"the render draws up to t = {ri * dt:.4f} s (baseline {rb * dt:.4f} s): "
                         f"the predictability horizon moved"))
    tol = meta["tolerances"]["pixel_rms"]
    if meta["png"] is None:
        if png is not None and png.exists():
            out.append(Failure(fid, "pixels", "the build drew a figure; the baseline has none (overflow)"))
    elif png is None or not png.exists():
        out.append(Failure(fid, "missing", f"the drift render {png} is missing from the build"))
    else:
        rms, _diff, err = _pixel_rms(baseline_dir / meta["png"], png, workdir)
        msg = f"render not comparable with the baseline: {err}" if err else f"render differs from the baseline: RMS {rms:.3f} (tolerance {tol:g}, 0-255 scale)"
        measures.append(("pixels", rms, tol, msg))
    return out, measures


def _n_members(meta: dict) -> int:
    return len(meta.get("ensemble", {}).get("members", ()))


def _robust_note(meta: dict, check: str, dev: float) -> str:
    """Whether round-off could explain a failed robust check, from the stored ensemble."""
    spread = meta["robust"][check]["spread"]
    n = _n_members(meta)
    if spread == 0:
        how = "left it exactly unchanged"
    elif not math.isfinite(dev):
        how = f"changed it by at most {spread:.3g} and never made it incomparable"
    else:
        how = f"changed it by at most {spread:.3g}, {dev / spread:.3g} times less than this"
    return f" [round-off cannot explain this: the {n} round-off perturbations measured with the baselines {how}]"


def _physics(check: str, inv: dict, meta: dict, dev: float, tol: float):
    """What a non-robust check is compared through. Returns ``(ok, description)``."""
    base, ens, params = meta["invariants"], meta["ensemble"], meta["params"]
    dt = params["dt"]
    allowed = ENERGY_ENVELOPE * ens["energy_drift_max"]
    if check == "status":
        return True, f"not compared: the round-off perturbations end it as {', '.join(ens['status'])}"
    if check == "t_end":
        lo, hi = meta["span"]["time"], (base["n_grid"] - 1) * dt
        return lo - 0.5 * dt <= inv["t_end"] <= hi + 0.5 * dt, (
            f"compared only through {lo:.4f} s <= t_end <= {hi:.4f} s (the arrays agree up to the first, the grid ends at the second)")
    if check == "r_min":
        hi = base["r_min_span"] + meta["tolerances"]["array_atol"]
        return 0 < inv["r_min"] <= hi, f"compared only through 0 < r_min <= {hi:.7g} m (the smallest r where the arrays are compared)"
    if check == "r_max":
        lo = base["r_max_span"] - meta["tolerances"]["array_atol"]
        mu, g = params["mu"], params["g"]
        if mu > 1:
            e0 = base["energy0"]
            hi = (e0 + abs(e0) * allowed) / (g * (mu - 1))
            return lo <= inv["r_max"] <= hi, (
                f"compared only through {lo:.7g} m <= r_max <= {hi:.7g} m (the largest r where the arrays are compared; "
                f"the energy bound E/(g (mu - 1)) with a relative energy error up to {allowed:.3g})")
        return lo <= inv["r_max"], f"compared only through r_max >= {lo:.7g} m (mu <= 1: energy does not bound r)"
    if check == "energy_drift":
        lo = base["energy_drift_span"] - energy_tolerance(base["energy_drift_span"], meta["span"]["index"])
        return lo <= inv["energy_drift"] <= allowed, (
            f"compared only through {max(lo, 0):.3g} <= drift <= {allowed:.3g} (at least the drift where the arrays are "
            f"compared; at most {ENERGY_ENVELOPE:g} x the largest drift of the round-off perturbations)")
    if check == "energy_final":
        return abs(inv["energy_final"]) <= allowed, f"compared only through |final error| <= {allowed:.3g}"
    if check == "render_span":
        return True, "not compared: the round-off perturbations draw different spans"
    wide = max(tol, ENERGY_ENVELOPE * meta["robust"][check]["spread"])
    return dev <= wide, f"compared only within {wide:.3g} ({ENERGY_ENVELOPE:g} x the round-off perturbations' spread)"


def compare_run(fid: str, data: dict, png: Path | None, meta: dict, baseline_dir: Path, workdir: Path, *, params: bool = True) -> list:
    """Compare one figure's build outputs with its baseline.

    Every measured check that the stored round-off ensemble left unchanged
    (``meta["robust"][check]["robust"]``) is compared with its tolerance; the
    others only through what holds whatever the round-off (:func:`_physics`).

    Parameters
    ----------
    fid : str
        Figure id.
    data : dict
        The build npz's content.
    png : Path or None
        The build's drift render (``None`` if absent).
    meta : dict
        The figure's manifest entry.
    baseline_dir : Path
        Folder holding ``<fid>.npz`` and ``<fid>.png``.
    workdir : Path
        Scratch folder for the image comparison (expected/actual/diff land here).
    params : bool
        Compare the run parameters too.

    Returns
    -------
    list of Failure
    """
    out = []
    if params:
        out += _compare_params(fid, data, meta["params"], "baseline")
    fails, measures = _measure_run(fid, data, png, meta, baseline_dir, workdir)
    out += fails
    inv = None
    for check, dev, tol, msg in measures:
        if meta["robust"].get(check, {"robust": True})["robust"]:
            if not dev <= tol:
                out.append(Failure(fid, check, msg + _robust_note(meta, check, dev)))
            continue
        if inv is None:
            inv = invariants(data, meta["span"]["index"])
        ok, how = _physics(check, inv, meta, dev, tol)
        if not ok:
            out.append(
                Failure(
                    fid,
                    check,
                    f"{msg}; round-off moves this check (the {_n_members(meta)} perturbations measured with the baselines "
                    f"by up to {meta['robust'][check]['spread']:.3g}), so it is {how}: that fails "
                    f"[round-off cannot explain this]",
                )
            )
    return out


def _flatten(x, prefix=""):
    if isinstance(x, dict):
        for k in sorted(x):
            yield from _flatten(x[k], f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(x, (list, tuple)):
        for i, v in enumerate(x):
            yield from _flatten(v, f"{prefix}[{i}]")
    else:
        yield prefix, x


def _ledger_table(ledger: dict) -> dict:
    claims = ledger.get("claims") if isinstance(ledger, dict) else None
    if not isinstance(claims, list):
        raise ValueError("ledger.json must hold {'claims': [ {id, verdict, measured}, ... ]}")
    out = {}
    for c in claims:
        if not isinstance(c, dict) or "id" not in c:
            raise ValueError(f"every ledger claim needs an 'id' (got {c!r:.80})")
        cid = str(c["id"])
        # the claim's verdict and, in order, every reading's and every part's (a part can change
        # while the claim's verdict does not)
        parts = [f"reading {i}: {r.get('verdict')}" + "".join(f"; part {j}: {p.get('verdict')}"
                                                             for j, p in enumerate(r.get("parts") or [], 1))
                 for i, r in enumerate(c.get("readings") or [], 1)]
        out[cid] = {"verdict": c.get("verdict"), "parts": parts, "measured": dict(_flatten(c.get("measured") or {}))}
    return out


def compare_ledger(actual: dict, expected: dict) -> list:
    """Compare a build's ledger with the baseline's (verdicts exactly, numbers with tolerance).

    Parameters
    ----------
    actual : dict
        The build's ``ledger.json`` content,
        ``{"claims": [{"id", "verdict", "measured": {...}, ...}, ...]}``.
    expected : dict
        The baseline's, same form.

    Returns
    -------
    list of Failure

    Raises
    ------
    ValueError
        If either is not of that form.
    """
    a = _ledger_table(actual)
    e = _ledger_table(expected)
    out = []
    for cid in sorted(set(e) - set(a)):
        out.append(Failure("ledger", "claims", f"claim {cid!r} is in the baselines but not in the build's ledger"))
    for cid in sorted(set(a) - set(e)):
        out.append(Failure("ledger", "claims", f"claim {cid!r} is in the build's ledger but not in the baselines"))
    for cid in sorted(set(a) & set(e)):
        ca, ce = a[cid], e[cid]
        if ca["verdict"] != ce["verdict"]:
            out.append(Failure("ledger", "verdict", f"claim {cid!r}: verdict {ca['verdict']!r} (baseline {ce['verdict']!r})"))
        elif ca["parts"] != ce["parts"]:
            out.append(Failure("ledger", "verdict", f"claim {cid!r}: verdicts of its readings and parts "
                               f"{ca['parts']} (baseline {ce['parts']})"))
        ma, me = ca["measured"], ce["measured"]
        for k in sorted(set(ma) | set(me)):
            if k not in ma or k not in me:
                out.append(Failure("ledger", "measured", f"claim {cid!r}: measured {k!r} only in {'baseline' if k in me else 'build'}"))
                continue
            va, ve = ma[k], me[k]
            num = lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)
            if num(va) and num(ve):
                if not _close(float(va), float(ve), LEDGER_RTOL, LEDGER_ATOL):
                    out.append(
                        Failure(
                            "ledger",
                            "measured",
                            f"claim {cid!r}: {k} = {va!r} (baseline {ve!r}, rel diff {abs(va - ve) / max(abs(ve), 1e-300):.3g} > {LEDGER_RTOL:g})",
                        )
                    )
            elif va != ve:
                out.append(Failure("ledger", "measured", f"claim {cid!r}: {k} = {va!r} (baseline {ve!r})"))
    return out


# --------------------------------------------------------------------------
# the gate
# --------------------------------------------------------------------------
def build_present(generated=None, *, catalogue=None) -> bool:
    """Whether a build was made at all: any catalogue figure's ``.ipynb`` or ``.npz`` exists.

    A test that needs the build skips only when this is False; a build that
    exists but lacks some outputs is gated (and fails with ``missing``).
    """
    generated = Path(generated or GENERATED_DIR)
    return any(
        (generated / f"{e.id}{ext}").exists() for e in load_catalogue(catalogue) for ext in (".ipynb", ".npz")
    )


def missing_outputs(generated=None, *, catalogue=None) -> list:
    """The build outputs (``<id>.npz``) of catalogue figures absent from ``generated``.

    Parameters
    ----------
    generated : path-like, optional
        Default ``book/generated``.
    catalogue : path-like, optional
        Default ``book/figures.yml``.

    Returns
    -------
    list of Path
        Empty when every catalogue figure has its npz.
    """
    generated = Path(generated or GENERATED_DIR)
    return [generated / f"{e.id}.npz" for e in load_catalogue(catalogue) if not (generated / f"{e.id}.npz").exists()]


def _read_manifest(baselines: Path) -> dict:
    path = baselines / MANIFEST_NAME
    if not path.exists():
        raise FileNotFoundError(f"no baselines: {path} is missing (run `make baselines` after `make book`)")
    manifest = json.loads(path.read_text(encoding="utf-8"))
    if manifest.get("format") != FORMAT:
        raise ValueError(
            f"baselines: {path} is in format {manifest.get('format')!r}, this gate reads format {FORMAT} "
            f"(with the round-off ensemble); run `make baselines` and review"
        )
    return manifest


def _report_owned(report_dir: Path):
    """The files of ``report_dir`` a previous drift report wrote (its marker), or ``None`` without one.

    A report of the layout before the marker existed (``report.txt`` and
    ``<id>/{expected,actual,diff}.png``) is recognised in the default
    :data:`REPORT_DIR` only (inside ``_build``, the build's own folder).
    """
    marker = report_dir / REPORT_MARKER
    try:
        data = json.loads(marker.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        data = None
    if isinstance(data, dict) and data.get("kind") == _REPORT_KIND and isinstance(data.get("files"), list):
        return {f for f in data["files"] if isinstance(f, str)} | {REPORT_MARKER}
    if report_dir.resolve() == REPORT_DIR.resolve() and report_dir.is_dir():
        from sam.core.atomicio import foreign_files

        files = foreign_files(report_dir, None)
        legacy = [f for f in files if f == "report.txt" or (f.count("/") == 1 and f.split("/")[1] in
                                                             ("expected.png", "actual.png", "diff.png"))]
        if "report.txt" in files and legacy == files:
            return set(files)
    return None


def _check_report_dir(report_dir: Path) -> None:
    """Refuse (before any work) a report folder that holds files no drift report wrote."""
    from sam.core.atomicio import check_owned_dir

    check_owned_dir(report_dir, _report_owned(Path(os.path.realpath(report_dir))), "--report", "a drift report")


def _clear_report(report_dir: Path) -> None:
    """Remove a previous drift report: only the files its marker lists (a folder of other files is refused)."""
    from sam.core.atomicio import check_owned_dir, remove_owned

    real = Path(os.path.realpath(report_dir))
    owned = _report_owned(real)
    check_owned_dir(report_dir, owned, "--report", "a drift report")
    if real.is_dir() and owned:  # a folder without our record (even an empty one) is the user's: left alone
        remove_owned(real, owned)


def _write_report(report_dir: Path, failures: list, baselines: Path, manifest: dict, generated: Path) -> None:
    """Write the report in a folder aside, then swap it in whole for the previous one (:func:`replace_dir`)."""
    from matplotlib.testing.compare import compare_images

    from sam.core import atomicio

    real = Path(os.path.realpath(report_dir))
    with atomicio.replace_dir(report_dir, _report_owned(real), "--report", "a drift report") as stage:
        written = []
        for fid in sorted({f.figure_id for f in failures}):
            meta = manifest["figures"].get(fid)
            if meta is None or meta.get("png") is None:
                continue
            dest = stage / fid
            dest.mkdir()
            exp = baselines / meta["png"]
            act = generated / f"{fid}.drift.png"
            atomicio.copy_file(exp, dest / "expected.png")
            written.append(f"{fid}/expected.png")
            if act.exists():
                atomicio.copy_file(act, dest / "actual.png")
                written.append(f"{fid}/actual.png")
                try:
                    res = compare_images(str(dest / "expected.png"), str(dest / "actual.png"), tol=0,
                                         in_decorator=True)
                except Exception:  # noqa: BLE001 - sizes differ: no diff image
                    res = None
                if res is not None:
                    Path(res["diff"]).rename(dest / "diff.png")
                    written.append(f"{fid}/diff.png")
        atomicio.write_text(stage / "report.txt", "\n".join(str(f) for f in failures) + "\n")
        written.append("report.txt")
        atomicio.write_text(stage / REPORT_MARKER,
                            json.dumps({"kind": _REPORT_KIND, "files": sorted(written)}, indent=1) + "\n")


def _check_distinct_folders(generated: Path, baselines: Path) -> None:
    """Refuse a build folder that is the baselines folder, or inside it, or holds it."""
    g, b = Path(os.path.realpath(generated)), Path(os.path.realpath(baselines))
    if g == b or g.is_relative_to(b) or b.is_relative_to(g):
        raise ValueError(f"--baselines {baselines} and --generated {generated}: the baselines and the build must be "
                         f"two separate folders (neither inside the other)")


def check(generated=None, baselines=None, *, catalogue=None, report_dir=None, ledger: bool = True) -> GateResult:
    """Run the drift gate on a build.

    Parameters
    ----------
    generated : path-like, optional
        The build outputs (default ``book/generated``).
    baselines : path-like, optional
        The baselines (default ``tests/baselines``).
    catalogue : path-like, optional
        The figure catalogue (default ``book/figures.yml``).
    report_dir : path-like, optional
        Where to write the images of failed figures (default
        ``_build/drift-report``); replaced on every failing run.
    ledger : bool
        Check the ledger (default True).

    Returns
    -------
    GateResult
    """
    t0 = time.perf_counter()
    generated = Path(generated or GENERATED_DIR)
    baselines = Path(baselines or BASELINE_DIR)
    report_dir = Path(report_dir or REPORT_DIR)
    if not generated.is_dir():
        raise ValueError(f"generated: {generated} is not a folder (build the book first: make book)")
    _check_distinct_folders(generated, baselines)
    _check_report_dir(report_dir)  # before any work: a folder of the user's is refused, never emptied
    manifest = _read_manifest(baselines)
    entries = load_catalogue(catalogue)
    failures = []
    here, then = _environment(), manifest.get("generated_from", {})
    warnings = tuple(
        f"{k} {here[k]} here, the baselines were made with {then.get(k)}: the arithmetic or the renders may differ"
        for k in ("numpy", "numba", "matplotlib") if then.get(k) != here[k]
    )
    ids = [e.id for e in entries]
    for fid in sorted(set(manifest["figures"]) - set(ids)):
        failures.append(Failure(fid, "baseline", "has a baseline but is not in the catalogue (removed? run `make baselines`)"))
    with tempfile.TemporaryDirectory(prefix="sam-drift-") as tmp:
        for entry in entries:
            fid = entry.id
            meta = manifest["figures"].get(fid)
            if meta is None:
                failures.append(Failure(fid, "baseline", "no baseline for this catalogue figure (new? run `make baselines` and review)"))
                continue
            npz = generated / f"{fid}.npz"
            if not npz.exists():
                failures.append(Failure(fid, "missing", f"{npz} is missing from the build"))
                continue
            try:
                data = _load_npz(npz)
            except ValueError as exc:  # a truncated or corrupt output: drift of the build, named
                failures.append(Failure(fid, "missing", str(exc)))
                continue
            if not _compare_params(fid, data, meta["params"], "baseline"):
                # matches the baseline but not the catalogue: a stale build, or
                # a notebook that ignores a parameter
                failures += _compare_params(fid, data, entry_params(entry), "catalogue")
            png = generated / f"{fid}.drift.png"
            failures += compare_run(fid, data, png, meta, baselines, Path(tmp) / fid)
        ledger_checked = False
        if ledger:
            bl, gl = baselines / LEDGER_NAME, generated / LEDGER_NAME
            if manifest.get("ledger") and not bl.exists():
                failures.append(Failure("ledger", "baseline", f"the manifest lists a ledger but {bl} is missing"))
            elif manifest.get("ledger") and not gl.exists():
                failures.append(Failure("ledger", "missing", f"{gl} is missing from the build (the baselines include a ledger)"))
            elif not manifest.get("ledger") and gl.exists():
                failures.append(Failure("ledger", "baseline", f"the build has {gl} but the baselines have no ledger (run `make baselines` and review)"))
            elif manifest.get("ledger"):
                ledger_checked = True
                try:
                    failures += compare_ledger(
                        json.loads(gl.read_text(encoding="utf-8")), json.loads(bl.read_text(encoding="utf-8"))
                    )
                except (ValueError, AttributeError, TypeError) as exc:
                    failures.append(Failure("ledger", "claims", f"cannot read {gl}: {exc}"))
    written = None
    if failures:
        _write_report(report_dir, failures, baselines, manifest, generated)
        written = report_dir
    else:
        _clear_report(report_dir)  # no stale report after a pass
    return GateResult(tuple(failures), tuple(ids), ledger_checked, written, time.perf_counter() - t0, warnings)


# --------------------------------------------------------------------------
# regeneration
# --------------------------------------------------------------------------
def _inputs_hash() -> str:
    """SHA-256 of what the build's outputs depend on: the package, the pins, the catalogue, the
    claims and the notebook templates. Unlike a git commit it is the same when the baselines are
    regenerated from the commit that holds them, so regeneration reproduces them byte for byte."""
    import hashlib

    h = hashlib.sha256()
    from sam.core._jit import package_sources

    files = package_sources(REPO_ROOT / "sam") + sorted((REPO_ROOT / "notebooks").glob("*.ipynb"))
    files += [REPO_ROOT / "requirements.txt", REPO_ROOT / "book" / "figures.yml", REPO_ROOT / "book" / "claims.yml"]
    for p in files:
        if p.exists():
            h.update(p.relative_to(REPO_ROOT).as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


def _environment() -> dict:
    """The library versions the arithmetic and the renders depend on."""
    import matplotlib
    import numba

    return {"numpy": np.__version__, "numba": numba.__version__, "matplotlib": matplotlib.__version__,
            "python": sys.version.split()[0]}


class _Run:
    """A build npz's content seen as a trajectory (``t, r, theta, status, t_end``)."""

    def __init__(self, data: dict):
        self.t = np.asarray(data["t"], dtype=float)
        self.r = np.asarray(data["r"], dtype=float)
        self.theta = np.asarray(data["theta"], dtype=float)
        self.status = str(data["status"])
        self.t_end = float(data["t_end"])


def robust_span(base, members, atol: float = SPAN_FRACTION * ARRAY_ATOL) -> int:
    """Last grid point up to which every member's ``r`` and ``theta`` stay within ``atol`` of ``base``.

    Parameters
    ----------
    base : trajectory-like (``r``, ``theta`` arrays)
    members : sequence of trajectory-like
    atol : float
        Default :data:`SPAN_FRACTION` x :data:`ARRAY_ATOL` (m, rad).

    Returns
    -------
    int
        At most ``len(base) - 1``; shorter members end it at their last point.
    """
    last = len(base.r) - 1
    for m in members:
        n = min(len(m.r), len(base.r))
        d = np.maximum(np.abs(m.r[:n] - base.r[:n]), np.abs(m.theta[:n] - base.theta[:n]))
        bad = ~(d <= atol)
        last = min(last, int(np.argmax(bad)) - 1 if bad.any() else n - 1)
    return max(last, 0)


def _ensemble(entry, data: dict, meta: dict, baselines: Path, workdir: Path) -> None:
    """Run the round-off ensemble on one figure and store in ``meta`` what it leaves unchanged.

    Fills ``meta["span"]`` (the arrays' robust span), then compares every
    member with the baseline like a build and fills ``meta["robust"]``
    (per check: robust, spread) and ``meta["ensemble"]``.
    """
    from sam.book.gate.artifacts import write_artifacts

    p = meta["params"]
    model = getattr(entry, "model", "sam")
    runs = [(run_member(p, m, model=model), run_member(p, m, dt=p["dt"] / 2, model=model)) for m in range(len(ENSEMBLE))]
    base = _Run(data)
    span = robust_span(base, [f for f, _ in runs])
    meta["span"] = {"index": span, "time": float(base.t[span]), "full": span == len(base.t) - 1,
                    "atol": SPAN_FRACTION * ARRAY_ATOL}
    meta["invariants"] = invariants(data, span)
    idx = _sample_indices(span)
    with atomicio.atomic_open(baselines / f"{entry.id}.npz", "wb") as fh:
        np.savez_compressed(fh, index=idx, t=base.t[idx], r=base.r[idx], theta=base.theta[idx])
    meta["robust"] = {}
    spreads, statuses, drifts, structural = {}, {meta["invariants"]["status"]}, [meta["invariants"]["energy_drift"]], set()
    for m, (full, half) in enumerate(runs):
        paths = write_artifacts(full, entry.id, workdir / f"member{m}", half=half)
        mdata = _load_npz(paths["npz"])
        fails, measures = _measure_run(entry.id, mdata, paths["png"], meta, baselines, workdir / f"cmp{m}")
        structural.update(f.check for f in fails)  # e.g. a member that overflows has no render
        for check, dev, tol, _msg in measures:
            spreads[check] = max(spreads.get(check, 0.0), dev)
            spreads.setdefault(check + " tol", tol)
        statuses.add(full.status)
        drifts.append(invariants(mdata)["energy_drift"])
    for check in sorted(k for k in spreads if not k.endswith(" tol")):
        tol = spreads[check + " tol"]
        meta["robust"][check] = {"robust": bool(spreads[check] <= ROBUST_FRACTION * tol), "spread": spreads[check], "tol": tol}
    meta["ensemble"] = {
        "members": [name for name, _, _ in ENSEMBLE],
        "status": sorted(statuses),
        "energy_drift_max": float(max(drifts)),
        "robust_fraction": ROBUST_FRACTION,
        "structural": sorted(structural),
    }


def regenerate(generated=None, baselines=None, *, catalogue=None, log=print) -> dict:
    """Rewrite the baselines from the current build (``make baselines``).

    For every figure: the predictability horizon and the render span
    (checked against what the build drew), the round-off ensemble
    (:data:`ENSEMBLE`, each member at ``dt`` and ``dt/2``, rendered and
    compared like a build), the robust span of the arrays, the downsampled
    arrays, the render, the invariants and, per check, whether round-off
    leaves it unchanged (``robust``) and by how much it moves it
    (``spread``); then the ledger.

    Parameters
    ----------
    generated, baselines, catalogue : path-like, optional
        As in :func:`check`.
    log : callable
        Progress messages.

    Returns
    -------
    dict
        The manifest written.

    Raises
    ------
    ValueError
        If a catalogue figure is missing from the build, its parameters are
        not the catalogue's, or its render is not what this checkout draws
        from its npz (a stale build: run ``make book`` first).
    """
    generated = Path(generated or GENERATED_DIR)
    baselines = Path(baselines or BASELINE_DIR)
    _check_distinct_folders(generated, baselines)
    owned = _baselines_owned(Path(os.path.realpath(baselines)))
    atomicio.check_owned_dir(baselines, owned, "--baselines", "a baselines folder")  # before any work
    entries = load_catalogue(catalogue)
    problems = []
    for e in entries:
        npz = generated / f"{e.id}.npz"
        if not npz.exists():
            problems.append(f"{e.id}: {npz} missing")
            continue
        fails = _compare_params(e.id, _load_npz(npz), entry_params(e), "catalogue")
        problems += [str(f) for f in fails]
    if problems:
        raise ValueError("generated: the build does not match the catalogue (run `make book` first): " + "; ".join(problems))
    with atomicio.replace_dir(baselines, owned, "--baselines", "a baselines folder") as stage:
        manifest = _regenerate_into(stage, generated, entries, catalogue, log)
    log(f"baselines written to {baselines}; review the diff (git diff --stat {baselines}) before committing")
    return manifest


def _baselines_owned(baselines: Path):
    """The files of ``baselines`` its manifest lists (itself, each figure's npz and png, the ledger),
    or ``None`` when it has no manifest this gate can read."""
    try:
        manifest = json.loads((baselines / MANIFEST_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(manifest, dict) or not isinstance(manifest.get("figures"), dict):
        return None
    owned = {MANIFEST_NAME}
    for fid, meta in manifest["figures"].items():
        owned.add(f"{fid}.npz")
        png = meta.get("png") if isinstance(meta, dict) else None
        if isinstance(png, str):
            owned.add(png)
    if manifest.get("ledger"):
        owned.add(LEDGER_NAME)
    return {f for f in owned if "/" not in f and f not in ("", ".", "..")}


def _regenerate_into(baselines: Path, generated: Path, entries, catalogue, log) -> dict:
    """:func:`regenerate`'s work, into the empty folder ``baselines`` (a staging folder), then validated."""
    from sam.book.gate.artifacts import render_drift_png

    manifest = {
        "format": FORMAT,
        "generated_from": _environment(),
        "tolerances": {
            "horizon_tol": HORIZON_TOL,
            "param_rtol": PARAM_RTOL,
            "r_range_rtol": R_RANGE_RTOL,
            "energy0_rtol": E0_RTOL,
            "energy_drift_rtol": DRIFT_RTOL,
            "energy_eps_per_step": ENERGY_EPS,
            "robust_fraction": ROBUST_FRACTION,
            "span_fraction": SPAN_FRACTION,
            "energy_envelope": ENERGY_ENVELOPE,
            "render_quantum": RENDER_QUANTUM,
            "t_end": "dt/2",
            "ledger_rtol": LEDGER_RTOL,
            "ledger_atol": LEDGER_ATOL,
        },
        "ledger": False,
        "figures": {},
    }
    manifest["generated_from"]["inputs_sha256"] = _inputs_hash()
    with tempfile.TemporaryDirectory(prefix="sam-baselines-") as tmp:
        for e in entries:
            data = _load_npz(generated / f"{e.id}.npz")
            p = entry_params(e)
            hz = horizon_between(_Run(data), run_member(p, -1, dt=p["dt"] / 2, model=e.model))
            ri = min(render_index(hz, p["dt"]), len(data["t"]) - 1)
            if int(data.get("drift_render_index", -1)) != ri:
                raise ValueError(
                    f"generated: {e.id}'s render draws up to point {data.get('drift_render_index')}, this checkout's "
                    f"horizon gives {ri}: a stale build (run `make book` first)"
                )
            has_png = data["status"] != "overflow"
            png = generated / f"{e.id}.drift.png"
            if has_png:
                probe = Path(tmp) / f"{e.id}.probe.png"
                render_drift_png(e.simulate(), probe, upto=ri)
                if probe.read_bytes() != png.read_bytes():
                    raise ValueError(f"generated: {png} is not what this checkout draws for {e.id} (run `make book` first)")
                atomicio.copy_file(png, baselines / f"{e.id}.png")
            meta = {
                "params": p,
                "horizon": {
                    "time": float(data["t"][min(hz.index, len(data["t"]) - 1)]),
                    "index": int(hz.index),
                    "full": bool(hz.full),
                    "tol": hz.tol,
                    "half_dt_status": hz.half_status,
                    "half_dt_t_end": hz.half_t_end,
                },
                "render": {"index": int(ri), "time": float(data["t"][ri])},
                "tolerances": {"array_atol": ARRAY_ATOL, "pixel_rms": PIXEL_RMS_TOL},
                "png": f"{e.id}.png" if has_png else None,
            }
            _ensemble(e, data, meta, baselines, Path(tmp) / e.id)
            meta["samples"] = int(len(_load_npz(baselines / f"{e.id}.npz")["index"]))
            manifest["figures"][e.id] = meta
            shaky = sorted(k for k, v in meta["robust"].items() if not v["robust"])
            log(
                f"{e.id:20s} horizon {meta['horizon']['time']:7.3f} s{'*' if hz.full else ' '} render to "
                f"{meta['render']['time']:7.3f} s, arrays to {meta['span']['time']:7.3f} s  "
                f"{meta['invariants']['status']:9s} t_end {meta['invariants']['t_end']:7.3f} s  "
                f"robust {len(meta['robust']) - len(shaky)}/{len(meta['robust'])}"
                + (f", not robust: {', '.join(shaky)}" if shaky else "")
            )
    ledger = generated / LEDGER_NAME
    if ledger.exists():
        content = json.loads(ledger.read_text(encoding="utf-8"))
        _ledger_table(content)  # validates the format
        atomicio.write_text(baselines / LEDGER_NAME, json.dumps(content, indent=1, sort_keys=True) + "\n")
        manifest["ledger"] = True
        log(f"ledger: {len(content['claims'])} claims")
    else:
        log(f"ledger: {ledger} not found; the baselines have no ledger")
    atomicio.write_text(baselines / MANIFEST_NAME, json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    # validated before it replaces anything: the set is complete and the build it was made from passes it
    listed = _baselines_owned(baselines)
    missing = sorted(f for f in (listed or ()) if not (baselines / f).is_file())
    if listed is None or missing:
        raise ValueError(f"--baselines: the new set is incomplete (missing {missing}); the old set is kept")
    with tempfile.TemporaryDirectory(prefix="sam-validate-") as tmp:
        res = check(generated, baselines, catalogue=catalogue, report_dir=Path(tmp) / "report")
    if not res.ok:
        raise ValueError("--baselines: the build does not pass the new baselines it was made from ("
                         + "; ".join(str(f) for f in res.failures[:3]) + "); the old set is kept")
    return manifest





# --------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------
def _check_paths(args) -> None:
    """The gate's path options checked at the door, before any work; ``ValueError`` naming the option as typed.

    ``--generated`` (and ``--baselines`` for a check) must be folders; ``--baselines`` for ``--regenerate`` and
    ``--report`` a folder or a new name in an existing folder (a dangling link is refused); ``--catalogue`` a
    regular file (a FIFO or a device is never read).
    """
    import stat

    def kind(flag, path):
        try:
            return path.lstat().st_mode if path.is_symlink() and not path.exists() else path.stat().st_mode
        except FileNotFoundError:
            return None
        except OSError as exc:
            raise ValueError(f"{flag} {path}: {exc.strerror or exc}") from None

    def folder(flag, path, may_be_new):
        m = kind(flag, path)
        if m is None and may_be_new:  # made with its missing folders (a fresh clone has no _build yet)
            up = path.absolute().parent
            while kind(flag, up) is None and up != up.parent:
                up = up.parent
            if not stat.S_ISDIR(kind(flag, up)):
                raise ValueError(f"{flag} {path}: {up} is not a folder")
            return
        if m is None:
            hint = " (run `make baselines` after `make book`)" if flag == "--baselines" else ""
            raise ValueError(f"{flag} {path}: no such folder{hint}")
        if stat.S_ISLNK(m):
            raise ValueError(f"{flag} {path}: a link to nothing")
        if not stat.S_ISDIR(m):
            raise ValueError(f"{flag} {path}: not a folder")

    def swappable(flag, path):
        """A folder replaced whole by a rename (:func:`sam.core.atomicio.replace_dir`): its real parent must
        accept a new folder, and it cannot be a mount point (a rename cannot move one)."""
        from sam.core.atomicio import unwritable

        real = Path(os.path.realpath(path))
        if os.path.ismount(real):
            raise ValueError(f"{flag} {path}: a mount point, which cannot be replaced whole; give a folder inside it")
        near = next(q for q in real.parents if q.is_dir())  # made as needed, from here
        why = unwritable(near)
        if why:
            raise ValueError(f"{flag} {path}: cannot write in {near} ({why})")

    folder("--generated", args.generated, False)
    folder("--baselines", args.baselines, args.regenerate)
    folder("--report", args.report, True)
    swappable("--report", args.report)
    if args.regenerate:
        swappable("--baselines", args.baselines)
    m = kind("--catalogue", args.catalogue)
    if m is None:
        raise ValueError(f"--catalogue {args.catalogue}: no such file")
    if not stat.S_ISREG(m):
        raise ValueError(f"--catalogue {args.catalogue}: not a regular file")
    from sam.book.catalogue import load_catalogue

    try:
        entries = load_catalogue(args.catalogue)
    except ValueError as exc:
        raise ValueError(f"--catalogue {args.catalogue}: {' '.join(str(exc).split())}") from None
    if not args.regenerate:
        _check_report_dir(args.report)  # a folder of the user's named by --report: said before the build's state
    # a folder holding none of the catalogue's outputs is no build at all: a usage error, not drift
    outputs = [args.generated / LEDGER_NAME] + [args.generated / f"{e.id}{ext}" for e in entries
                                                 for ext in (".ipynb", ".npz", ".drift.png")]
    if not any(p.exists() for p in outputs):
        raise ValueError(f"--generated {args.generated}: holds no build output (no {LEDGER_NAME} and none of the "
                         f"{len(entries)} catalogue figures' .npz, .ipynb or .drift.png; build the book first: make book)")
    del entries  # the other checks of the build against the catalogue are the gate's own
    g, b = Path(os.path.realpath(args.generated)), Path(os.path.realpath(args.baselines))
    nested = g == b or g in b.parents or b in g.parents  # the gate's own check names both options
    if not args.regenerate and not nested and not (args.baselines / MANIFEST_NAME).is_file():
        raise ValueError(f"--baselines {args.baselines}: no {MANIFEST_NAME} (run `make baselines` after `make book`)")


def main(argv=None, prog: str = "python -m sam book gate") -> int:
    """``python -m sam book gate``: run the gate (exit 1 on drift) or ``--regenerate``."""
    from sam.core.argparsing import Parser  # one-line errors, exit status 2

    p = Parser(prog=prog, description=__doc__.split("\n")[0])
    p.add_argument("--generated", type=Path, metavar="DIR", default=GENERATED_DIR, help=f"build outputs (default {GENERATED_DIR})")
    p.add_argument("--baselines", type=Path, metavar="DIR", default=BASELINE_DIR, help=f"baselines (default {BASELINE_DIR})")
    p.add_argument("--catalogue", type=Path, default=CATALOGUE_PATH, help=f"figure catalogue (default {CATALOGUE_PATH})")
    p.add_argument("--report", type=Path, metavar="DIR", default=REPORT_DIR, help=f"failure images (default {REPORT_DIR})")
    p.add_argument("--no-ledger", action="store_true", help="do not check ledger.json")
    p.add_argument("--regenerate", action="store_true", help="rewrite the baselines from the build (make baselines)")
    args = p.parse_args(argv)
    try:
        _check_paths(args)
        if args.regenerate:
            regenerate(args.generated, args.baselines, catalogue=args.catalogue)
            return 0
        res = check(args.generated, args.baselines, catalogue=args.catalogue, report_dir=args.report, ledger=not args.no_ledger)
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except OSError as exc:  # e.g. a full disk: the old report or baselines are kept whole
        where = f" {exc.filename}" if exc.filename else ""
        print(f"error: cannot write{where}: {exc.strerror or exc} (nothing was replaced)", file=sys.stderr)
        return 1
    print(res.summary())
    return 0 if res.ok else 1


if __name__ == "__main__":
    sys.exit(main())
