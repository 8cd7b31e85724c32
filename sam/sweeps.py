"""Sweeps over the mass ratio: the seed paper's Program 2 at scale.

The paper's second program integrates one trajectory per value of ``mu`` over
a range (for instance ``mu = 1`` to ``20`` in steps of ``0.002``), saves one
polar image per ``mu`` and prints the total calculation time; it reports
about 10,000 images in 3 hours. This module does the same with

* the same compiled RK4 step as :func:`sam.simulate`
  (:func:`sam.integrate.rk4_step`) with the same stopping rules, in a kernel
  (:func:`summary_rows`) that advances :data:`SWEEP_LANES` trajectories
  (different ``mu``) in each loop iteration, so their libm latencies
  overlap, and summarises each on the fly without storing it; a row equals
  ``SweepRow.from_trajectory(sam.simulate(mu, ...))`` exactly (tested for
  completed, singular and overflow runs). With ``--images`` the trajectories
  are needed anyway, and rows are read off them;
* one summary row per ``mu`` (:class:`SweepRow`: outcome, time reached,
  ``r`` range, energy bound, relative energy drift) instead of keeping
  trajectories: memory stays flat in the number of ``mu``;
* chunks of ``mu`` as tasks for any :class:`concurrent.futures.Executor`
  (default: local processes);
* for the command line, results streamed to disk in chunks, each written
  atomically, so an interrupted sweep resumes without recomputing finished
  chunks and ends with a byte-identical ``summary.csv``;
* opt-in diagnostics (``diagnostics=True``, ``--diagnostics``): each row also
  carries :func:`sam.classify.classify` of the same trajectory
  (:attr:`SweepRow.diagnostics`, a :class:`sam.classify.Classification`) and
  ``summary.csv`` gains one column per field of ``Classification`` that is not
  already a summary column (:data:`DIAGNOSTICS_COLUMNS`: ``size``,
  ``singular``, ``bounded``, ``unbounded``, ``lyapunov``, ``lyapunov_half``,
  ``lyapunov_status``, ``lyapunov_t``, ``chaotic``, ``return_distance``,
  ``return_time``, ``periodic``, ``motion``). Those chunks integrate with
  :func:`sam.simulate` (classify needs the trajectory) and each ``mu`` also
  pays for a Lyapunov run (two trajectories) over ``max(lyap_horizon,
  t_max)`` s (default :data:`sam.classify.LYAP_HORIZON`), several times the
  cost of the plain summary (``benchmarks/sweep.py --quick`` prints both
  per ``mu`` in one run). Without it the rows, ``summary.csv`` and the chunk
  files are byte-identical to those of a sweep without the option.

Python API
----------
>>> import math, sam
>>> rows = sam.sweep([2.0, 2.5, 3.0], theta0=math.pi / 2, t_max=80.0)
>>> rows[0].status
'completed'

``sam.sweep`` returns a ``list`` of frozen :class:`SweepRow`, one per input
``mu`` in input order; :func:`as_columns` turns them into numpy arrays and
:func:`write_summary` / :func:`read_summary` into and from CSV.

Command line
------------
::

    python -m sam sweep --mu-start 1 --mu-stop 20 --mu-step 0.002 \\
        --theta0 90 --t-max 80 --out DIR [--images] [--diagnostics]
        [--lyap-horizon S] [--workers N] [--resume]

writes ``DIR/sweep.json`` (the parameters), ``DIR/chunks/`` (one CSV per
chunk, the resume record), ``DIR/summary.csv`` and, with ``--images``,
``DIR/images/mu_01.000.png`` ... (one paper-style PNG per ``mu``, named by
the exact grid value, so the names sort in ``mu`` order). Angles are in
degrees at the command line and in radians in the Python API. ``sweep.json``
records ``diagnostics`` and ``lyap_horizon``; ``--resume`` with a different
setting is refused (exit status 2), as for any other parameter.

The grid is ``mu_k = start + k * step`` evaluated in exact decimal arithmetic
on the numbers as written and rounded once to float (so ``1 + 4500 * 0.002``
is exactly the float ``10.0``, with no accumulated error), for
``k = 0, 1, ...`` up to and including ``stop`` when it lies on the grid. At
most :data:`MAX_SWEEP_VALUES` values.

Scale-out
---------
Any :class:`concurrent.futures.Executor` runs the chunks, for instance a Dask
cluster (dask is *not* a dependency of ``sam``; install ``distributed``
yourself)::

    from dask.distributed import Client
    client = Client("tcp://scheduler:8786")        # or Client() for a LocalCluster
    rows = sam.sweep(sam.sweeps.MuGrid(1, 20, 0.002), theta0=math.pi / 2,
                     t_max=80.0, executor=client.get_executor())
    sam.sweeps.run_to_directory(sam.sweeps.MuGrid(1, 20, 0.002), "DIR",
                                theta0=math.pi / 2, t_max=80.0,
                                executor=client.get_executor(), images=True)

Workers only compute (rows and PNG bytes are returned to the caller, which
does all the writing), so the workers need ``sam`` installed but no shared
file system.
"""
from __future__ import annotations

import concurrent.futures as cf
import csv
import io
import json
import math
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from pathlib import Path

import numba
import numpy as np

from .atomicio import atomic_open, check_output_dir, write_bytes
from .classify import LYAP_HORIZON, MOTIONS, Classification, classify
from .integrate import STATUS_CODES, warn_equilibrium, build_run, rk4_step, simulate
from .model import energy_bound
from .params import SAMParams, check_finite
from .trajectory import STATUSES
from .runspec import DT, G, THRESHOLD, T_MAX

__all__ = [
    "MAX_SWEEP_VALUES",
    "DEFAULT_CHUNK_SIZE",
    "IMAGE_DPI",
    "SUMMARY_COLUMNS",
    "DIAGNOSTICS_COLUMNS",
    "MuGrid",
    "SweepRow",
    "SweepReport",
    "SWEEP_LANES",
    "point_energy",
    "summary_rows",
    "sweep",
    "run_to_directory",
    "write_summary",
    "read_summary",
    "as_columns",
    "catalogue_marks",
    "atlas_figure",
    "thumbnail_figure",
    "image_title",
    "PaperImageWriter",
]

#: Largest number of mu values in one sweep (a grid or a list). At 1e6 values
#: the summary is ~100 MB of CSV and a full-resolution sweep ~1 day of CPU.
MAX_SWEEP_VALUES = 1_000_000
#: Number of mu values per task (and per chunk file).
DEFAULT_CHUNK_SIZE = 64
#: Resolution of the images of ``--images`` (the paper's 6.4 x 4.8 in figure).
IMAGE_DPI = 72
#: Columns of ``summary.csv``, in order (the fields of :class:`SweepRow`).
SUMMARY_COLUMNS = ("mu", "status", "t_end", "n_points", "r_min", "r_max", "energy_bound", "energy_drift")
#: Extra columns of ``summary.csv`` with diagnostics: the fields of
#: :class:`sam.classify.Classification` (in its order) that are not already in
#: :data:`SUMMARY_COLUMNS` (``status``, ``t_end``, ``r_min``, ``r_max`` and
#: ``energy_bound`` are the same numbers, computed the same way).
DIAGNOSTICS_COLUMNS = tuple(f for f in Classification.__dataclass_fields__ if f not in SUMMARY_COLUMNS)

_MANIFEST = "sweep.json"
_SUMMARY = "summary.csv"
_CHUNKS = "chunks"
_IMAGES = "images"
_FORMAT = 1


# --------------------------------------------------------------------------
# the grid
# --------------------------------------------------------------------------
def _decimal(name: str, value) -> Decimal:
    x = check_finite(name, value)
    try:
        return Decimal(repr(x))
    except InvalidOperation:  # pragma: no cover - repr of a finite float is always valid
        raise ValueError(f"{name} must be a real number (got {value!r})") from None


@dataclass(frozen=True)
class MuGrid:
    """The grid ``mu_k = start + k * step``, ``k = 0 .. count - 1``, up to ``stop``.

    Each value is computed exactly in decimal arithmetic from the shortest
    decimal representation of ``start`` and ``step`` and rounded once to the
    nearest float; ``stop`` is included when it lies on the grid.

    Parameters
    ----------
    start, stop : float
        First value and upper end, ``0 < start <= stop`` (``mu > 0``).
    step : float
        Spacing, ``> 0``.

    Raises
    ------
    ValueError
        Naming ``mu_start``, ``mu_stop`` or ``mu_step`` if a value is not a
        finite number, ``start > stop``, ``step <= 0``, or the grid would have
        more than :data:`MAX_SWEEP_VALUES` values.
    """

    start: float
    stop: float
    step: float

    def __post_init__(self):
        start = _decimal("mu_start", self.start)
        stop = _decimal("mu_stop", self.stop)
        step = _decimal("mu_step", self.step)
        if step <= 0:
            raise ValueError(f"mu_step must be > 0 (got {self.step!r}); allowed range: (0, inf)")
        if start <= 0:
            raise ValueError(f"mu_start must be > 0 (got {self.start!r}); mu = M/m is in (0, inf)")
        if start > stop:
            raise ValueError(f"mu_start must be <= mu_stop (got mu_start={self.start!r}, mu_stop={self.stop!r})")
        count = int((stop - start) // step) + 1
        if count > MAX_SWEEP_VALUES:
            raise ValueError(
                f"the grid mu_start={self.start!r} .. mu_stop={self.stop!r} by mu_step={self.step!r} has "
                f"{count:,} values, more than the cap of {MAX_SWEEP_VALUES:,} (sam.sweeps.MAX_SWEEP_VALUES); "
                f"use a larger mu_step or a narrower range"
            )
        object.__setattr__(self, "start", float(start))
        object.__setattr__(self, "stop", float(stop))
        object.__setattr__(self, "step", float(step))

    @property
    def _d(self):
        return Decimal(repr(self.start)), Decimal(repr(self.stop)), Decimal(repr(self.step))

    @property
    def count(self) -> int:
        """Number of values."""
        start, stop, step = self._d
        return int((stop - start) // step) + 1

    def __len__(self) -> int:
        return self.count

    def decimal(self, k: int) -> Decimal:
        """The exact value ``start + k * step`` as a ``Decimal``."""
        if not 0 <= k < self.count:
            raise IndexError(f"grid index {k} out of range [0, {self.count})")
        start, _, step = self._d
        return start + k * step

    def values(self, k0: int = 0, k1: int | None = None) -> np.ndarray:
        """The float values ``mu_k`` for ``k0 <= k < k1`` (default: all)."""
        k1 = self.count if k1 is None else k1
        start, _, step = self._d
        return np.array([float(start + k * step) for k in range(k0, k1)], dtype=np.float64)

    def __iter__(self):
        return iter(self.values())

    def labels(self, k0: int = 0, k1: int | None = None) -> list[str]:
        """Fixed-width decimal labels of the values (``"01.000"``), sortable as text.

        Integer digits: those of ``stop`` (at least 2); decimals: those of
        ``start`` and ``step`` as written (at least 3).
        """
        k1 = self.count if k1 is None else k1
        start, stop, step = self._d
        decimals = max(3, -min(start.normalize().as_tuple().exponent, step.normalize().as_tuple().exponent, 0))
        width = max(2, len(str(int(stop)))) + 1 + decimals
        return [format(start + k * step, f"0{width}.{decimals}f") for k in range(k0, k1)]


# --------------------------------------------------------------------------
# one row per mu
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepRow:
    """The summary of one trajectory of a sweep (one line of ``summary.csv``).

    Attributes
    ----------
    mu : float
        Mass ratio.
    status : str
        ``"completed"``, ``"singular"`` or ``"overflow"`` (:data:`sam.STATUSES`).
    t_end : float
        Time reached in s (:attr:`sam.Trajectory.t_end`).
    n_points : int
        Grid points computed (``len(trajectory)``).
    r_min, r_max : float
        Smallest and largest ``r`` over the computed points, in m.
    energy_bound : float
        Largest ``r`` allowed by energy conservation in m (``inf`` for ``mu <= 1``),
        :meth:`sam.Trajectory.energy_bound`.
    energy_drift : float
        Largest relative energy error, :meth:`sam.Trajectory.energy_drift`.
    diagnostics : sam.classify.Classification or None
        ``classify(trajectory)`` in diagnostics mode, else ``None``; in CSV
        its fields :data:`DIAGNOSTICS_COLUMNS` follow :data:`SUMMARY_COLUMNS`.
        Its numbers may be NaN (not computed), so two rows computed apart
        compare unequal with ``==`` then; compare fields NaN-aware (as the tests do).
    """

    mu: float
    status: str
    t_end: float
    n_points: int
    r_min: float
    r_max: float
    energy_bound: float
    energy_drift: float
    diagnostics: Classification | None = None

    @classmethod
    def from_trajectory(cls, traj, *, diagnostics=False, lyap_horizon=LYAP_HORIZON) -> "SweepRow":
        """The row of a :class:`sam.Trajectory`, from its own methods.

        With ``diagnostics``, also ``sam.classify.classify(traj, lyap_horizon=lyap_horizon)``.
        """
        return cls(
            mu=float(traj.mu),
            status=traj.status,
            t_end=float(traj.t_end),
            n_points=len(traj),
            r_min=float(traj.r.min()),
            r_max=float(traj.r.max()),
            energy_bound=float(traj.energy_bound()),
            energy_drift=float(traj.energy_drift()),
            diagnostics=classify(traj, lyap_horizon=lyap_horizon) if diagnostics else None,
        )

    def csv_fields(self) -> list[str]:
        """The row as CSV fields; floats, booleans and ``None`` as ``repr`` (exact round trip)."""
        fields = [self.status if f == "status" else repr(getattr(self, f)) for f in SUMMARY_COLUMNS]
        if self.diagnostics is not None:
            for f in DIAGNOSTICS_COLUMNS:
                v = getattr(self.diagnostics, f)
                fields.append(v if isinstance(v, str) else repr(v))
        return fields

    @classmethod
    def from_csv_fields(cls, values) -> "SweepRow":
        n, nd = len(SUMMARY_COLUMNS), len(SUMMARY_COLUMNS) + len(DIAGNOSTICS_COLUMNS)
        if len(values) not in (n, nd):
            raise ValueError(
                f"a summary row has {n} fields, or {nd} with diagnostics (got {len(values)}: {values!r})"
            )
        d = dict(zip(SUMMARY_COLUMNS, values))
        if d["status"] not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES} (got {d['status']!r})")
        diagnostics = None
        if len(values) == nd:
            extra = {f: _parse_field(f, v) for f, v in zip(DIAGNOSTICS_COLUMNS, values[n:])}
            shared = {f: d[f] if f == "status" else float(d[f])
                      for f in Classification.__dataclass_fields__ if f in SUMMARY_COLUMNS}
            diagnostics = Classification(**shared, **extra)
        return cls(
            mu=float(d["mu"]),
            status=d["status"],
            t_end=float(d["t_end"]),
            n_points=int(d["n_points"]),
            r_min=float(d["r_min"]),
            r_max=float(d["r_max"]),
            energy_bound=float(d["energy_bound"]),
            energy_drift=float(d["energy_drift"]),
            diagnostics=diagnostics,
        )


_BOOLS = {"True": True, "False": False}


def _parse_field(name: str, text: str):
    """One diagnostics field from its CSV text, by the type ``Classification`` declares."""
    kind = str(Classification.__dataclass_fields__[name].type)
    if kind == "str":
        return text
    if kind == "float":
        return float(text)
    if kind in ("bool", "bool | None"):
        allowed = dict(_BOOLS, **({"None": None} if kind != "bool" else {}))
        if text not in allowed:
            raise ValueError(f"{name} must be one of {sorted(allowed)} in a summary row (got {text!r})")
        return allowed[text]
    raise ValueError(f"diagnostics column {name} has an unsupported type {kind!r}")  # pragma: no cover


def _columns(diagnostics: bool) -> tuple:
    return SUMMARY_COLUMNS + DIAGNOSTICS_COLUMNS if diagnostics else SUMMARY_COLUMNS


def _has_diagnostics(rows) -> bool:
    """Whether the rows carry diagnostics: all of them or none (else ValueError)."""
    flags = {row.diagnostics is not None for row in rows}
    if len(flags) > 1:
        raise ValueError("rows must all have diagnostics or none of them (got a mixture)")
    return flags == {True}


def _csv_text(rows, *, header: bool, diagnostics: bool = False) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    if header:
        w.writerow(_columns(diagnostics))
    for row in rows:
        w.writerow(row.csv_fields())
    return buf.getvalue()


def _atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and ``os.replace`` (:mod:`sam.atomicio`)."""
    write_bytes(path, data)


def write_summary(rows, path) -> None:
    """Write rows as CSV to ``path``, atomically.

    Header :data:`SUMMARY_COLUMNS`, followed by :data:`DIAGNOSTICS_COLUMNS`
    when the rows carry diagnostics (all of them or none, else ``ValueError``).
    """
    rows = list(rows)
    _atomic_write(Path(path), _csv_text(rows, header=True, diagnostics=_has_diagnostics(rows)).encode())


def read_summary(path) -> list[SweepRow]:
    """Read a ``summary.csv`` (or a chunk file without header) back into rows, exactly (diagnostics too)."""
    with open(path, newline="", encoding="utf-8") as fh:
        lines = list(csv.reader(fh))
    if lines and tuple(lines[0]) in (_columns(False), _columns(True)):
        lines = lines[1:]
    return [SweepRow.from_csv_fields(v) for v in lines]


def as_columns(rows) -> dict[str, np.ndarray]:
    """Rows as a dict of numpy arrays keyed by :data:`SUMMARY_COLUMNS`.

    When the rows carry diagnostics, also by :data:`DIAGNOSTICS_COLUMNS`
    (booleans as ``bool``, ``bounded`` as ``object`` since it may be ``None``,
    text as ``str``, numbers as ``float64``).
    """
    rows = list(rows)
    out = {}
    for f in SUMMARY_COLUMNS:
        vals = [getattr(r, f) for r in rows]
        dtype = object if f == "status" else np.int64 if f == "n_points" else np.float64
        out[f] = np.array(vals, dtype=dtype)
    out["status"] = out["status"].astype(str)
    if rows and _has_diagnostics(rows):
        for f in DIAGNOSTICS_COLUMNS:
            kind = str(Classification.__dataclass_fields__[f].type)
            dtype = {"str": str, "float": np.float64, "bool": np.bool_}.get(kind, object)
            out[f] = np.array([getattr(r.diagnostics, f) for r in rows], dtype=dtype)
    return out


# --------------------------------------------------------------------------
# images
# --------------------------------------------------------------------------
def image_title(mu: float, r0: float, theta0_deg: float, t_max: float) -> str:
    """The text of :func:`sam.figures.paper_title` in plain Unicode.

    Parsing a new mathtext title costs about 40 ms per image, so sweep images
    use the same words and numbers without mathtext.
    """
    return "SAM for \u03bc = %.3f, r\u2080 = %.3f, \u03b8\u2080 = %.3f\u00b0, t_max = %.2f" % (
        mu,
        r0,
        theta0_deg,
        t_max,
    )


class PaperImageWriter:
    """Renders many paper-style polar images with one figure.

    A fresh matplotlib figure costs ~180 ms; this one is built once (by
    :func:`sam.figures.draw_paper_axes`, the one home of the style), its
    static part (background, angular grid and labels) is rendered once and
    restored for each image, and only the radial axis, the curve and the
    title are redrawn (the result is pixel-identical to a full redraw; a test
    checks it). Agg directly, no pyplot. Not thread-safe: one per task.

    Parameters
    ----------
    dpi : int
        Resolution of the paper's 6.4 x 4.8 in figure (default :data:`IMAGE_DPI`).
    """

    def __init__(self, dpi: int = IMAGE_DPI):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.dpi = dpi
        self.figure = Figure(figsize=(6.4, 4.8), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.figure)
        self.ax = self.figure.add_subplot(111, projection="polar")
        self._line = None
        self._title = None
        self._background = None

    def _setup(self, traj):
        from .figures import draw_paper_axes

        draw_paper_axes(self.ax, traj)
        self._line = self.ax.lines[-1]
        self._title = self.ax.set_title(" ", y=1.06)
        for artist in (self._line, self._title, self.ax.yaxis):
            artist.set_animated(True)
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(self.figure.bbox)

    def render(self, traj) -> np.ndarray:
        """Draw ``traj``; return the RGBA pixels (a view, valid until the next call)."""
        from .figures import PAPER_SIGN, OverflowTrajectoryError

        if traj.status == "overflow":
            raise OverflowTrajectoryError(traj.message)
        if self._background is None:
            self._setup(traj)
        self._line.set_data(PAPER_SIGN * traj.theta, traj.r)
        self.ax.relim()
        self.ax.autoscale_view()
        self._title.set_text(
            image_title(traj.mu, traj.initial.r0, math.degrees(traj.initial.theta0), traj.config.t_max)
        )
        self.canvas.restore_region(self._background)
        self.ax.draw_artist(self.ax.yaxis)
        self.ax.draw_artist(self._line)
        self.ax.draw_artist(self._title)
        return np.asarray(self.canvas.buffer_rgba())

    def png(self, traj) -> bytes:
        """The image of ``traj`` as PNG bytes (deterministic for the same pixels)."""
        from PIL import Image

        pixels = self.render(traj)
        h, w = pixels.shape[:2]
        buf = io.BytesIO()
        Image.frombuffer("RGBA", (w, h), pixels.tobytes(), "raw", "RGBA", 0, 1).save(
            buf, format="png", compress_level=1
        )
        return buf.getvalue()


# --------------------------------------------------------------------------
# the compiled summary kernel
# --------------------------------------------------------------------------
#: Trajectories advanced together in one loop iteration of the summary kernel
#: (interleaved lanes: measured by ``benchmarks/sweep.py``).
SWEEP_LANES = 2


@numba.njit(cache=True, inline="always")
def point_energy(r, rdot, theta, thetadot, mu, g):
    """:func:`sam.model.energy` of one state, compiled, in numpy's operation order.

    ``0.5 * (1 + mu) * rdot**2 + 0.5 * r**2 * thetadot**2 + g * r * (mu - cos(theta))``
    evaluated left to right with the squares as products, which is what
    numpy does on arrays (``a**2`` is ``np.square``, ``np.cos`` is libm's
    ``cos`` here); a test checks bit-for-bit equality with
    :func:`sam.model.energy` on stored trajectories. Used only by the sweep
    kernel, which never stores the trajectory.
    """
    return 0.5 * (1 + mu) * (rdot * rdot) + 0.5 * (r * r) * (thetadot * thetadot) + g * r * (mu - math.cos(theta))


@numba.njit(cache=True, error_model="numpy")
def _summary_kernel(mus, lanes, r0, rdot0, theta0, thetadot0, g, dt, n, r_stop):
    """Integrate one trajectory per ``mu`` with :func:`sam.integrate.rk4_step`, ``lanes`` at a time.

    Each loop iteration advances every busy lane by one step (independent
    trajectories, so their libm latencies overlap); a lane that stops is
    refilled with the next ``mu``. The stopping rules are those of
    ``sam.integrate._rk4_paper``: before each step, ``r <= r_stop`` stops a
    lane (code 1, singular); a non-finite update stops it (code 2, overflow;
    the failed step is dropped); otherwise it completes after ``n - 1`` steps
    (code 0). Every computed point (the initial one included) enters the
    summary as it is computed: ``r`` range and ``max |E - E0|`` (NaN if any
    ``E - E0`` is NaN, as ``np.max`` does).

    Returns ``(n_points, code, r_min, r_max, max_abs_energy_error, e0)``, one entry per ``mu``.
    """
    m = mus.size
    npts = np.zeros(m, np.int64)
    code = np.zeros(m, np.int64)
    rmin = np.empty(m)
    rmax = np.empty(m)
    emax = np.empty(m)
    e0s = np.empty(m)
    st = np.empty((lanes, 4))
    job = np.full(lanes, -1, np.int64)
    steps = np.zeros(lanes, np.int64)
    lmin = np.empty(lanes)
    lmax = np.empty(lanes)
    le0 = np.empty(lanes)
    lmx = np.empty(lanes)
    lnan = np.zeros(lanes, np.bool_)
    nxt = 0
    busy = 0
    for k in range(lanes):
        if nxt < m:
            job[k] = nxt
            nxt += 1
            busy += 1
    for k in range(lanes):
        if job[k] >= 0:
            st[k, 0] = r0
            st[k, 1] = rdot0
            st[k, 2] = theta0
            st[k, 3] = thetadot0
            steps[k] = 0
            lmin[k] = r0
            lmax[k] = r0
            le0[k] = point_energy(r0, rdot0, theta0, thetadot0, mus[job[k]], g)
            lmx[k] = 0.0
            lnan[k] = False
    while busy > 0:
        for k in range(lanes):
            jk = job[k]
            if jk < 0:
                continue
            mu = mus[jk]
            y0 = st[k, 0]
            y1 = st[k, 1]
            y2 = st[k, 2]
            y3 = st[k, 3]
            # the summary of point steps[k], the state this iteration starts from
            if y0 < lmin[k]:
                lmin[k] = y0
            if y0 > lmax[k]:
                lmax[k] = y0
            d = abs(point_energy(y0, y1, y2, y3, mu, g) - le0[k])
            if d > lmx[k]:
                lmx[k] = d
            elif d != d:
                lnan[k] = True
            done = -1
            if steps[k] == n - 1:
                done = 0
            elif y0 <= r_stop:
                done = 1
            else:
                z0, z1, z2, z3 = rk4_step(y0, y1, y2, y3, mu, g, dt)
                if not (math.isfinite(z0) and math.isfinite(z1) and math.isfinite(z2) and math.isfinite(z3)):
                    done = 2
                else:
                    st[k, 0] = z0
                    st[k, 1] = z1
                    st[k, 2] = z2
                    st[k, 3] = z3
                    steps[k] += 1
            if done >= 0:
                npts[jk] = steps[k] + 1
                code[jk] = done
                rmin[jk] = lmin[k]
                rmax[jk] = lmax[k]
                emax[jk] = math.nan if lnan[k] else lmx[k]
                e0s[jk] = le0[k]
                if nxt < m:
                    job[k] = nxt
                    st[k, 0] = r0
                    st[k, 1] = rdot0
                    st[k, 2] = theta0
                    st[k, 3] = thetadot0
                    steps[k] = 0
                    lmin[k] = r0
                    lmax[k] = r0
                    le0[k] = point_energy(r0, rdot0, theta0, thetadot0, mus[nxt], g)
                    lmx[k] = 0.0
                    lnan[k] = False
                    nxt += 1
                else:
                    job[k] = -1
                    busy -= 1
    return npts, code, rmin, rmax, emax, e0s


def summary_rows(mus, run: dict, lanes: int = SWEEP_LANES) -> list[SweepRow]:
    """The rows of ``mus`` from the compiled kernel, without storing trajectories.

    Equal, field by field, to ``SweepRow.from_trajectory(sam.simulate(mu, **run))``
    (tests check it for completed, singular and overflow runs).

    Parameters
    ----------
    mus : sequence of float
        Mass ratios, each ``> 0``.
    run : dict
        Keyword arguments of :func:`sam.simulate` other than ``mu`` (all of them).
    lanes : int, default :data:`SWEEP_LANES`
        Trajectories interleaved in one loop iteration, ``>= 1``.
    """
    if isinstance(lanes, bool) or not isinstance(lanes, (int, np.integer)) or lanes < 1:
        raise ValueError(f"lanes must be an integer >= 1 (got {lanes!r})")
    mus = [float(m) for m in mus]
    if not mus:
        return []
    params, initial, config = build_run(mus[0], **run)
    for mu in mus[1:]:
        SAMParams(mu=mu, g=params.g)
    warn_equilibrium(initial, 3)
    npts, code, rmin, rmax, emax, e0s = _summary_kernel(
        np.array(mus, dtype=np.float64),
        int(lanes),
        initial.r0,
        initial.rdot0,
        initial.theta0,
        initial.thetadot0,
        params.g,
        config.dt,
        config.n_points,
        config.threshold * initial.r0,
    )
    y0 = np.array(initial.as_tuple())
    rows = []
    for i, mu in enumerate(mus):
        e0 = e0s[i]
        scale = abs(e0) if e0 != 0 else 1.0  # as Trajectory.energy_drift
        m = int(npts[i])
        rows.append(
            SweepRow(
                mu=mu,
                status=STATUS_CODES[code[i]],
                t_end=float((m - 1) * config.dt),
                n_points=m,
                r_min=float(rmin[i]),
                r_max=float(rmax[i]),
                energy_bound=float(energy_bound(y0, SAMParams(mu=mu, g=params.g))),
                energy_drift=float(emax[i] / scale),
            )
        )
    return rows


# --------------------------------------------------------------------------
# tasks
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class _ChunkTask:
    index: int
    mus: tuple
    run: dict
    image_dpi: int | None = None  # None: no images
    lyap_horizon: float | None = None  # None: no diagnostics


def _run_chunk(task: _ChunkTask):
    """Compute one chunk: ``(index, rows, pngs)`` (``pngs[i]`` is None without images or on overflow).

    Without images and diagnostics, the compiled summary kernel; otherwise
    :func:`sam.simulate` per ``mu`` (the images and ``classify`` need the trajectory).
    """
    diagnostics = task.lyap_horizon is not None
    if not task.image_dpi and not diagnostics:
        return task.index, summary_rows(task.mus, task.run), [None] * len(task.mus)
    writer = PaperImageWriter(task.image_dpi) if task.image_dpi else None
    rows, pngs = [], []
    for mu in task.mus:
        traj = simulate(mu, **task.run)
        rows.append(SweepRow.from_trajectory(traj, diagnostics=diagnostics, lyap_horizon=task.lyap_horizon))
        pngs.append(writer.png(traj) if writer is not None and traj.status != "overflow" else None)
    return task.index, rows, pngs


def _check_lyap_horizon(diagnostics, lyap_horizon):
    """``lyap_horizon`` as a float when ``diagnostics`` (validated), else ``None``."""
    if not isinstance(diagnostics, (bool, np.bool_)):
        raise ValueError(f"diagnostics must be True or False (got {diagnostics!r})")
    if not diagnostics:
        return None
    h = check_finite("lyap_horizon", lyap_horizon)
    if h <= 0:
        raise ValueError(f"lyap_horizon must be > 0 s (got {lyap_horizon!r}); allowed range: (0, inf)")
    return float(h)


#: prctl option: signal sent to this process when its parent dies (Linux).
_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent_pid: int) -> str:
    """Make this worker process end when ``parent_pid`` (the sweep) dies.

    On Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)``: the kernel kills the
    worker when its parent ends, even by ``kill -9``, even while the worker is
    inside compiled code. Elsewhere, a daemon thread that polls the parent's
    pid once a second. Returns ``"prctl"`` or ``"poll"``.
    """
    how = "poll"
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0:
                how = "prctl"
        except (OSError, AttributeError):  # pragma: no cover - no libc prctl
            pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)
    if how == "poll":  # pragma: no cover - not Linux

        def watch():
            while os.getppid() == parent_pid:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, daemon=True, name="sam-parent-watch").start()
    return how


def _init_worker(parent_pid: int):  # pragma: no cover - runs in worker processes
    """Worker set-up: die with the parent; default SIGTERM; ignore SIGINT.

    The parent's own SIGTERM handler (stop between chunks) is inherited by a
    forked worker and would make it ignore ``kill``: restore the default.
    Ctrl-C goes to the whole process group: the parent handles it and stops
    cleanly instead of every worker printing a traceback.
    """
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent_pid)


def _default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _check_workers(workers):
    if workers is None:
        return _default_workers()
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1 (got {workers!r})")
    return int(workers)


def _check_chunk_size(chunk_size):
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size must be an integer >= 1 (got {chunk_size!r})")
    return int(chunk_size)


def _warm(tasks):
    """Compile (or load) the kernel and import matplotlib here, before the
    pool forks, so that every worker inherits them instead of paying again.
    Returns an iterator equivalent to ``tasks``."""
    import itertools

    first = next(tasks, None)
    if first is None:
        return iter(())
    run = dict(first.run, t_max=2.5 * first.run["dt"])
    simulate(first.mus[0], **run)
    summary_rows(first.mus[:1], run)
    if first.lyap_horizon is not None:  # the Lyapunov kernel
        classify(simulate(first.mus[0], **dict(run, t_max=0.5)), lyap_horizon=0.5)
    if first.image_dpi:
        import matplotlib.backends.backend_agg  # noqa: F401
        import matplotlib.figure  # noqa: F401
        import matplotlib.projections.polar  # noqa: F401
        import PIL.Image  # noqa: F401

        from . import figures  # noqa: F401
    return itertools.chain([first], tasks)


def _execute(tasks, *, executor, workers, max_pending, on_result, on_submitted=None, stop=None):
    """Run ``tasks`` (an iterable of _ChunkTask) and call ``on_result(*result)`` as each finishes.

    ``executor=None`` with one worker runs in this process; otherwise a local
    process pool is created (and shut down) unless an executor is given. At
    most ``max_pending`` tasks are in flight, so memory stays bounded.
    ``stop()`` (optional) is polled between chunks; when it returns true the
    run ends with ``KeyboardInterrupt``, keeping every finished chunk.
    """
    tasks = iter(tasks)

    def check():
        if stop is not None and stop():
            raise KeyboardInterrupt

    if executor is None and workers == 1:
        if on_submitted:
            on_submitted()
        for task in tasks:
            check()
            on_result(*_run_chunk(task))
        return
    own = executor is None
    if own:
        tasks = _warm(tasks)
        executor = cf.ProcessPoolExecutor(max_workers=workers, initializer=_init_worker, initargs=(os.getpid(),))
    pending = set()
    unhandled = []
    announced = False
    try:
        exhausted = False
        while True:
            while not exhausted and len(pending) < max_pending:
                task = next(tasks, None)
                if task is None:
                    exhausted = True
                    break
                pending.add(executor.submit(_run_chunk, task))
            if not announced:
                announced = True
                if on_submitted:
                    on_submitted()
            if not pending:
                break
            check()
            done, pending = cf.wait(pending, timeout=0.25, return_when=cf.FIRST_COMPLETED)
            unhandled = sorted(done, key=id)
            while unhandled:
                on_result(*unhandled[0].result())
                unhandled.pop(0)
    except BaseException:
        for fut in pending:
            fut.cancel()
        # Keep what has already finished: results received but not yet saved.
        for fut in unhandled + [f for f in pending if f.done()]:
            if not fut.cancelled() and fut.exception() is None:
                try:
                    on_result(*fut.result())
                except Exception:  # pragma: no cover - best effort while failing
                    pass
        if own:
            executor.shutdown(wait=False, cancel_futures=True)
            own = False
        raise
    finally:
        if own:
            executor.shutdown(wait=True)


def _max_pending(max_pending, executor, workers) -> int:
    """Tasks in flight: as given, else 4 per worker (16 workers assumed for a foreign executor)."""
    if max_pending is not None:
        if isinstance(max_pending, bool) or not isinstance(max_pending, (int, np.integer)) or max_pending < 1:
            raise ValueError(f"max_pending must be an integer >= 1 (got {max_pending!r})")
        return int(max_pending)
    if executor is not None:
        return 4 * int(getattr(executor, "_max_workers", 16))
    return 4 * workers


def _validated_run(first_mu, theta0, r0, rdot0, thetadot0, g, t_max, dt, threshold) -> dict:
    """Validate the shared run parameters with :mod:`sam.params`; return the kwargs of simulate."""
    _, initial, config = build_run(first_mu, theta0, r0, rdot0, thetadot0, g, t_max, dt, threshold)
    return dict(
        theta0=initial.theta0,
        r0=initial.r0,
        rdot0=initial.rdot0,
        thetadot0=initial.thetadot0,
        g=float(g),
        t_max=config.t_max,
        dt=config.dt,
        threshold=config.threshold,
    )


def sweep(
    mus,
    *,
    theta0,
    r0=1.0,
    rdot0=0.0,
    thetadot0=0.0,
    g=G,
    t_max=T_MAX,
    dt=DT,
    threshold=THRESHOLD,
    executor=None,
    workers=None,
    chunk_size=DEFAULT_CHUNK_SIZE,
    max_pending=None,
    diagnostics=False,
    lyap_horizon=LYAP_HORIZON,
) -> list[SweepRow]:
    """Integrate one trajectory per ``mu`` and summarise each (the paper's Program 2, without images).

    Parameters
    ----------
    mus : iterable of float or MuGrid
        Mass ratios, each ``> 0``; at most :data:`MAX_SWEEP_VALUES`.
    theta0, r0, rdot0, thetadot0, g, t_max, dt, threshold
        As in :func:`sam.simulate` (SI units, angles in radians), shared by every ``mu``.
    executor : concurrent.futures.Executor, optional
        Runs chunks of ``chunk_size`` values as tasks (``executor.submit``),
        e.g. a ``ThreadPoolExecutor``, a ``ProcessPoolExecutor`` or
        ``dask.distributed.Client(...).get_executor()``. It is not shut down.
        Default: a local ``ProcessPoolExecutor`` with ``workers`` processes,
        or this process when ``workers == 1`` or there is only one chunk.
    workers : int, optional
        Processes of the default executor (default: the CPUs available).
    chunk_size : int, default :data:`DEFAULT_CHUNK_SIZE`
        Values of ``mu`` per task.
    max_pending : int, optional
        Tasks in flight at once, which bounds memory (default: 4 per worker;
        for a foreign executor 4 per ``executor._max_workers``, or 64 when it
        has no such attribute, as a Dask executor: pass it for a large cluster).
    diagnostics : bool, default False
        Also classify each trajectory (:attr:`SweepRow.diagnostics`, from
        :func:`sam.classify.classify`); integrates with :func:`sam.simulate`
        and costs a Lyapunov run per ``mu``.
    lyap_horizon : float, default :data:`sam.classify.LYAP_HORIZON`
        Passed to ``classify`` (s, ``> 0``); used only with ``diagnostics``.

    Returns
    -------
    list of SweepRow
        One row per ``mu``, in the order given; equal to
        ``SweepRow.from_trajectory(sam.simulate(mu, ...), diagnostics=diagnostics,
        lyap_horizon=lyap_horizon)``.

    Raises
    ------
    ValueError
        Before any work, for a bad ``mu`` (naming ``mu``), a bad shared
        parameter (by :mod:`sam.params`), too many values, or bad
        ``workers`` / ``chunk_size`` / ``lyap_horizon``.
    """
    horizon = _check_lyap_horizon(diagnostics, lyap_horizon)
    mus = [float(m) for m in (mus.values() if isinstance(mus, MuGrid) else mus)]
    if len(mus) > MAX_SWEEP_VALUES:
        raise ValueError(f"mus has {len(mus):,} values, more than the cap of {MAX_SWEEP_VALUES:,} (sam.sweeps.MAX_SWEEP_VALUES)")
    if not mus:
        return []
    run = _validated_run(mus[0], theta0, r0, rdot0, thetadot0, g, t_max, dt, threshold)
    from .params import SAMParams

    for mu in mus:
        SAMParams(mu=mu, g=run["g"])
    workers = _check_workers(workers)
    chunk_size = _check_chunk_size(chunk_size)
    n_chunks = -(-len(mus) // chunk_size)
    if executor is None and n_chunks == 1:
        workers = 1
    tasks = (
        _ChunkTask(index=i, mus=tuple(mus[i * chunk_size : (i + 1) * chunk_size]), run=run, lyap_horizon=horizon)
        for i in range(n_chunks)
    )
    results: dict[int, list] = {}

    def keep(index, rows, _pngs):
        results[index] = rows

    _execute(
        tasks,
        executor=executor,
        workers=workers,
        max_pending=_max_pending(max_pending, executor, workers),
        on_result=keep,
    )
    return [row for i in range(n_chunks) for row in results[i]]


# --------------------------------------------------------------------------
# sweeps streamed to a directory (the command line)
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepReport:
    """What :func:`run_to_directory` did.

    Attributes
    ----------
    out : Path
        The output directory.
    count : int
        Values of mu in the sweep.
    computed : int
        Values computed by this call (the others were finished by an earlier, interrupted run).
    chunks, chunks_computed : int
        Chunks in the sweep and computed by this call.
    images : int
        Images written by this call.
    elapsed : float
        Wall time of this call in s.
    statuses : dict
        Number of rows per outcome over the whole sweep.
    motions : dict or None
        With diagnostics, the number of rows per ``motion``
        (:data:`sam.classify.MOTIONS`) over the whole sweep; else ``None``.
    """

    out: Path
    count: int
    computed: int
    chunks: int
    chunks_computed: int
    images: int
    elapsed: float
    statuses: dict
    motions: dict | None = None

    @property
    def summary_path(self) -> Path:
        return self.out / _SUMMARY


def _manifest(grid: MuGrid, run: dict, chunk_size: int, image_dpi, lyap_horizon=None) -> dict:
    return {
        "format": _FORMAT,
        "grid": {"mu_start": grid.start, "mu_stop": grid.stop, "mu_step": grid.step, "count": grid.count},
        "run": run,
        "chunk_size": chunk_size,
        "images": bool(image_dpi),
        "image_dpi": image_dpi,
        "diagnostics": lyap_horizon is not None,
        "lyap_horizon": lyap_horizon,
        "columns": list(_columns(lyap_horizon is not None)),
    }


def _compare_manifest(old: dict, new: dict, out: Path) -> None:
    """Raise ValueError naming the first parameter that differs from the interrupted run."""
    if old.get("format") != _FORMAT:
        raise ValueError(f"{out / _MANIFEST}: unknown format {old.get('format')!r}; start a new --out directory")
    pairs = [(k, old["grid"].get(k), v) for k, v in new["grid"].items()]
    pairs += [(k, old["run"].get(k), v) for k, v in new["run"].items()]
    pairs += [(k, old.get(k), new[k]) for k in ("chunk_size", "images", "image_dpi")]
    # sweeps from before the diagnostics mode have no such keys: they had none
    pairs += [(k, old.get(k, default), new[k]) for k, default in (("diagnostics", False), ("lyap_horizon", None))]
    for name, a, b in pairs:
        if a != b:
            raise ValueError(
                f"--resume: {name} differs from the interrupted run in {out} (was {a!r}, now {b!r}); "
                f"resume with the same parameters or use a new --out directory"
            )


def _read_manifest(path: Path) -> dict:
    """``sweep.json`` as a dict; ``ValueError`` naming the file when it is unreadable or corrupt."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ValueError(f"--resume: {path} is unreadable or corrupt ({' '.join(str(exc).split())}); "
                         f"it is not the record of an interrupted sweep: use a new --out directory") from None
    if not isinstance(data, dict) or not isinstance(data.get("grid"), dict) or not isinstance(data.get("run"), dict):
        raise ValueError(f"--resume: {path} is corrupt (no 'grid' and 'run' records); use a new --out directory")
    return data


def _chunk_path(out: Path, index: int) -> Path:
    return out / _CHUNKS / f"chunk-{index:06d}.csv"


def _finished_chunks(out: Path, grid: MuGrid, chunk_size: int, n_chunks: int) -> set[int]:
    done = set()
    for i in range(n_chunks):
        p = _chunk_path(out, i)
        if p.is_file():
            expected = min(chunk_size, grid.count - i * chunk_size)
            with open(p, "rb") as fh:
                if fh.read().count(b"\n") == expected:
                    done.add(i)
    return done


def _remove_temporaries(out: Path) -> None:
    for d in (out, out / _CHUNKS, out / _IMAGES):
        if d.is_dir():
            for p in d.glob(".*.tmp"):
                p.unlink(missing_ok=True)


def run_to_directory(
    grid: MuGrid,
    out,
    *,
    theta0,
    r0=1.0,
    rdot0=0.0,
    thetadot0=0.0,
    g=G,
    t_max=T_MAX,
    dt=DT,
    threshold=THRESHOLD,
    images=False,
    image_dpi=IMAGE_DPI,
    resume=False,
    executor=None,
    workers=None,
    chunk_size=DEFAULT_CHUNK_SIZE,
    max_pending=None,
    progress=False,
    stop=None,
    diagnostics=False,
    lyap_horizon=LYAP_HORIZON,
    dry_run=False,
) -> SweepReport | None:
    """Run a sweep over ``grid``, streaming results to ``out`` (what ``python -m sam sweep`` does).

    Files: ``out/sweep.json`` (parameters), ``out/chunks/chunk-NNNNNN.csv``
    (the rows of chunk N, no header; written atomically when the chunk is
    complete, after its images), ``out/summary.csv`` (header and all rows in
    ``mu`` order, written at the end) and, with ``images``,
    ``out/images/mu_<label>.png`` (:meth:`MuGrid.labels`; none for an
    ``"overflow"`` run, which the paper does not draw).

    Parameters
    ----------
    grid : MuGrid
    out : path
        Output directory; created if missing. Must be empty (or absent)
        unless ``resume``.
    theta0, r0, rdot0, thetadot0, g, t_max, dt, threshold
        As in :func:`sam.simulate` (radians).
    images : bool
        Also write one paper-style PNG per mu at ``image_dpi``.
    diagnostics, lyap_horizon
        As in :func:`sweep`: with ``diagnostics`` the chunk files and
        ``summary.csv`` also have the columns :data:`DIAGNOSTICS_COLUMNS`.
    resume : bool
        Continue an interrupted sweep in ``out``: finished chunks are kept,
        the others computed; the parameters must equal those in ``out/sweep.json``.
    executor, workers, chunk_size, max_pending
        As in :func:`sweep`.
    progress : bool
        Show a tqdm progress bar (rate, time left) on stderr.
    stop : callable, optional
        Polled between chunks; when it returns true, the run stops with
        ``KeyboardInterrupt`` after saving every finished chunk (the command
        line sets it from SIGINT and SIGTERM).
    dry_run : bool
        Only check: raise what a run would raise before any work, then
        return ``None``, having written, created and removed nothing (the
        command line checks its options so before it starts a cluster).

    Returns
    -------
    SweepReport
        ``None`` with ``dry_run``.

    Raises
    ------
    ValueError
        Before any work: bad parameters, ``out`` not empty without
        ``resume``, or parameters differing from the run being resumed.
    """
    t_start = time.perf_counter()
    if not isinstance(grid, MuGrid):
        raise ValueError(f"grid must be a sam.sweeps.MuGrid (got {type(grid).__name__})")
    run = _validated_run(grid.start, theta0, r0, rdot0, thetadot0, g, t_max, dt, threshold)
    workers = _check_workers(workers)
    chunk_size = _check_chunk_size(chunk_size)
    horizon = _check_lyap_horizon(diagnostics, lyap_horizon)
    if images:
        if isinstance(image_dpi, bool) or not isinstance(image_dpi, (int, np.integer)) or not 10 <= image_dpi <= 600:
            raise ValueError(f"image_dpi must be an integer in [10, 600] (got {image_dpi!r})")
        image_dpi = int(image_dpi)
    else:
        image_dpi = None
    out = Path(out)
    manifest = _manifest(grid, run, chunk_size, image_dpi, horizon)
    check_output_dir(out, "--out", create=False)  # a file, or under a regular file
    try:
        existing = out.is_dir() and any(out.iterdir())
    except OSError as exc:
        raise ValueError(f"--out {out}: cannot read the directory ({exc.strerror or exc})") from None
    if existing and not resume:
        raise ValueError(
            f"--out {out} is not empty; use --resume to continue the sweep there, or choose a new directory"
        )
    if existing:
        mpath = out / _MANIFEST
        if not mpath.is_file():
            raise ValueError(f"--resume: {out} is not empty and has no {_MANIFEST}; it is not a sweep directory")
        _compare_manifest(_read_manifest(mpath), manifest, out)
    if dry_run:
        return None
    if existing:
        _remove_temporaries(out)
    created = not out.exists()
    try:
        if not existing:  # the manifest first: a directory with anything in it has one
            check_output_dir(out, "--out")  # creates it; refuses /proc/..., read-only, ...
            _atomic_write(out / _MANIFEST, (json.dumps(manifest, indent=2) + "\n").encode())
        (out / _CHUNKS).mkdir(exist_ok=True)
        if image_dpi:
            (out / _IMAGES).mkdir(exist_ok=True)
    except OSError as exc:
        if created and out.is_dir() and not any(out.iterdir()):
            out.rmdir()
        raise ValueError(f"--out {out}: cannot write the sweep there ({exc.strerror or exc})") from None

    n_chunks = -(-grid.count // chunk_size)
    done = _finished_chunks(out, grid, chunk_size, n_chunks)
    todo = [i for i in range(n_chunks) if i not in done]
    n_done = sum(min(chunk_size, grid.count - i * chunk_size) for i in done)

    def tasks():
        for i in todo:
            k0, k1 = i * chunk_size, min(grid.count, (i + 1) * chunk_size)
            yield _ChunkTask(
                index=i, mus=tuple(grid.values(k0, k1)), run=run, image_dpi=image_dpi, lyap_horizon=horizon
            )

    state = {"computed": 0, "chunks": 0, "images": 0, "bar": None}

    def start_bar():
        if progress:
            from tqdm import tqdm

            state["bar"] = tqdm(
                total=grid.count, initial=n_done, unit="mu", desc="sweep", file=sys.stderr, dynamic_ncols=True
            )

    def save(index, rows, pngs):
        k0 = index * chunk_size
        labels = grid.labels(k0, k0 + len(rows))
        for label, png in zip(labels, pngs):
            if png is not None:
                _atomic_write(out / _IMAGES / f"mu_{label}.png", png)
                state["images"] += 1
        _atomic_write(_chunk_path(out, index), _csv_text(rows, header=False).encode())
        state["computed"] += len(rows)
        state["chunks"] += 1
        if state["bar"] is not None:
            state["bar"].update(len(rows))

    try:
        _execute(
            tasks(),
            executor=executor,
            workers=workers,
            max_pending=_max_pending(max_pending, executor, workers),
            on_result=save,
            on_submitted=start_bar,
            stop=stop,
        )
    finally:
        if state["bar"] is not None:
            state["bar"].close()

    # The summary, from the chunk files in order (streamed: flat memory).
    counts = dict.fromkeys(STATUSES, 0)
    motions = dict.fromkeys(MOTIONS, 0) if horizon is not None else None
    with atomic_open(out / _SUMMARY, "wb") as fh:
        fh.write(_csv_text([], header=True, diagnostics=horizon is not None).encode())
        for i in range(n_chunks):
            data = _chunk_path(out, i).read_bytes()
            for line in data.decode().splitlines():
                counts[line.split(",", 2)[1]] += 1
                if motions is not None:  # motion is the last column
                    motions[line.rsplit(",", 1)[1]] += 1
            fh.write(data)
    return SweepReport(
        out=out,
        count=grid.count,
        computed=state["computed"],
        chunks=n_chunks,
        chunks_computed=state["chunks"],
        images=state["images"],
        elapsed=time.perf_counter() - t_start,
        statuses=counts,
        motions=motions,
    )


# --------------------------------------------------------------------------
# the atlas (book)
# --------------------------------------------------------------------------
def catalogue_marks(entries, *, mu_min, mu_max, **run) -> list:
    """Catalogue figures that belong to a sweep: ``[(entry, SweepRow), ...]``.

    An entry belongs when its run parameters (``FigureEntry.simulate_kwargs()``,
    radians) equal ``run`` (the sweep's keyword arguments of :func:`sam.simulate`)
    and ``mu_min <= entry.mu <= mu_max``. Each is integrated
    (``entry.simulate()``) and summarised, so it can be marked on the atlas even
    when its ``mu`` is not on the sweep's grid.
    """
    out = []
    for e in entries:
        kw = e.simulate_kwargs()
        if mu_min <= e.mu <= mu_max and all(kw.get(k) == v for k, v in run.items()):
            out.append((e, SweepRow.from_trajectory(e.simulate())))
    return out


_STATUS_COLORS = {"completed": "tab:blue", "singular": "tab:red", "overflow": "k"}


def atlas_figure(rows, marks=(), *, r0=None, figsize=(9.0, 9.5)):
    """Four panels against mu: outcome, ``t_end``, ``r_min`` and ``r_max`` (with the energy bound).

    Parameters
    ----------
    rows : sequence of SweepRow
    marks : sequence of (FigureEntry, SweepRow)
        Catalogue figures (:func:`catalogue_marks`), drawn as labelled
        vertical lines and open markers.
    r0 : float, optional
        Initial length, drawn as a reference line on the ``r_max`` panel.
    """
    import matplotlib.pyplot as plt

    c = as_columns(rows)
    fig, axes = plt.subplots(4, 1, figsize=figsize, sharex=True, layout="constrained")
    ax_s, ax_t, ax_rmin, ax_rmax = axes
    mu = c["mu"]
    for k, status in enumerate(STATUSES):
        sel = c["status"] == status
        color = _STATUS_COLORS[status]
        ax_s.plot(mu[sel], np.full(sel.sum(), k), "|", ms=12, color=color, label=f"{status} ({sel.sum()})")
        for ax, col in ((ax_t, "t_end"), (ax_rmin, "r_min"), (ax_rmax, "r_max")):
            ax.plot(mu[sel], c[col][sel], ".", ms=2.5, color=color, label=status if ax is ax_rmax else None)
    ax_s.set_yticks(range(len(STATUSES)), STATUSES)
    ax_s.set_ylim(-0.6, len(STATUSES) - 0.4)
    ax_s.set_ylabel("outcome")
    ax_s.legend(loc="upper right", fontsize="small", ncols=3)
    ax_t.set_ylabel(r"$t_{end}$ (s)")
    ax_rmin.set_ylabel(r"$r_{min}$ (m)")
    ax_rmin.set_yscale("log")
    bound = c["energy_bound"]
    finite = np.isfinite(bound)
    ax_rmax.plot(mu[finite], bound[finite], "-", color="tab:green", lw=1.2, label="energy bound")
    if r0 is not None:
        ax_rmax.axhline(r0, color="0.5", lw=0.8, ls=":", label=r"$r_0$")
    ax_rmax.set_ylabel(r"$r_{max}$ (m)")
    ax_rmax.set_yscale("log")
    ax_rmax.set_xlabel(r"$\mu = M/m$")
    for j, (entry, row) in enumerate(marks):
        for ax in axes:
            ax.axvline(row.mu, color="tab:purple", lw=0.8, ls="--", alpha=0.7)
        for ax, col in ((ax_t, "t_end"), (ax_rmin, "r_min"), (ax_rmax, "r_max")):
            ax.plot(row.mu, getattr(row, col), "o", mfc="none", mec="tab:purple", ms=7)
        ax_s.annotate(
            entry.id, (row.mu, STATUSES.index(row.status)), xytext=(2, 6 + 13 * (j % 3)),
            textcoords="offset points", rotation=60, fontsize="x-small", color="tab:purple",
        )
    ax_rmax.legend(loc="upper right", fontsize="small", ncols=2)
    return fig


def thumbnail_figure(trajectories, *, ncols=4, size=2.2):
    """A montage of small paper-style polar plots, titled by mu and outcome."""
    import matplotlib.pyplot as plt

    from .figures import draw_paper_axes

    trajectories = list(trajectories)
    nrows = max(1, -(-len(trajectories) // ncols))
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(ncols * size, nrows * (size + 0.3)), subplot_kw={"projection": "polar"},
        layout="constrained", squeeze=False,
    )
    for ax in axes.flat[len(trajectories):]:
        ax.set_visible(False)
    for ax, traj in zip(axes.flat, trajectories):
        if traj.status == "overflow":
            ax.set_visible(False)
            continue
        draw_paper_axes(ax, traj)
        ax.set_xticklabels([])
        ax.set_yticklabels([])
        ax.set_title(f"\u03bc = {traj.mu:.3f}\n{traj.status}", fontsize="small")
    return fig
