"""The figure-drift gate: the build's figures against committed baselines.

``make test`` builds the book and then runs this gate (``tests/test_drift.py``);
it is also a command::

    python -m sam.drift [--generated DIR] [--baselines DIR] [--report DIR]
    python -m sam.drift --regenerate          # = make baselines

What is checked
---------------
The gate reads what the executed figure notebooks left in ``book/generated/``
(:func:`sam.artifacts.write_artifacts`: ``<id>.npz`` with the plotted arrays
and the run parameters, ``<id>.drift.png``, a text-free render) and the claims
ledger ``ledger.json``, never a recomputation, so a notebook that drifts from
``sam`` is caught too. For every entry of the catalogue ``book/figures.yml``
it compares with ``tests/baselines/`` (``manifest.json``, ``<id>.npz``,
``<id>.png``, ``ledger.json``):

* **parameters**: the run parameters in the build's npz must equal the
  baseline's and the catalogue's (relative 1e-12); a mismatch is a failure of
  its own, named ``parameters``.
* **arrays up to the predictability horizon**: ``r`` (m) and ``theta`` (rad)
  at the stored sample points (every point, or an evenly strided subset of at
  most :data:`MAX_SAMPLES`) up to the figure's horizon, with absolute
  tolerance :data:`ARRAY_ATOL` = 1e-6. The horizon is measured at baseline
  time with :func:`predictability_horizon`: the first grid time at which
  ``sam.simulate`` at ``dt`` and at ``dt/2`` differ by more than 1e-6 in ``r``
  or ``theta`` (the whole run when they never do). Up to it, two
  integrations that differ by a whole halving of the step still agree to
  1e-6, so any legitimate round-off difference of another machine (1e-16
  seeds, growing no faster than the truncation difference) stays far below
  the tolerance: **robust across machines**.
* **invariants of the whole run** (what is left to compare after the horizon,
  where a chaotic orbit is no longer predictable point by point): ``status``
  exactly; ``t_end`` within ``dt/2`` (the same grid point); ``r_min`` and
  ``r_max`` within ``1e-6 * max(r0, baseline r_max)``; the initial energy
  ``E0`` within relative 1e-12; the relative energy drift
  ``max |E - E0| / |E0|`` and the final relative energy error within 1% of the
  baseline drift (+1e-14): an integrator's error is reproducible to that
  level, and halving or doubling ``dt`` changes it 16-fold.
* **pixels**: RMS difference (0-255 scale) of the drift render against the
  baseline render with :func:`matplotlib.testing.compare.compare_images`,
  tolerance :data:`PIXEL_RMS_TOL` = 0.5.

These tolerances are tight: the build is bit-reproducible on one machine, so
the same machine always passes with zero difference. Whether a check is also
robust *across machines* is measured per figure at baseline time and stored
in the manifest (``fragile``): the figure is integrated again with ``r0``
moved by one unit in the last place and the gate is run on that perturbed
run; every check that this round-off-sized perturbation already fails is
recorded with its magnitude. Chaotic orbits past their horizon (their
invariants, ``t_end`` of a late singularity, their pixels) typically are
fragile in this sense; a failure of a fragile check says so in its message:
on a *different* machine such a failure alone is expected, and the remedy is
to regenerate there and review.

* **ledger**: every claim's ``verdict`` exactly; every number in its
  ``measured`` (nested dicts/lists are flattened) within relative
  :data:`LEDGER_RTOL` = 1e-6 (+ :data:`LEDGER_ATOL` = 1e-12); strings and
  booleans exactly; claims added or removed are failures. Once the baselines
  hold a ledger, a build without ``ledger.json`` fails; a build whose ledger
  is not in the baselines fails too (it would be ungated).

On failure the gate prints one line per failure naming the figure, what
differs and by how much, and writes the expected, actual and diff images of
every failed figure and a ``report.txt`` into the report folder (default
``_build/drift-report/``), whose path it prints. Exit status: 0 pass, 1
drift, 2 bad input.

Regenerating the baselines
--------------------------
``make baselines`` (``python -m sam.drift --regenerate``, after ``make
book``) rewrites ``tests/baselines/`` from the current build: it checks that
the build's parameters are the catalogue's, measures each figure's horizon
and fragility, and stores downsampled arrays (``np.savez_compressed``), the
renders, the invariants and the ledger. Use it only after an *intended*
change (a catalogue edit, a deliberate change of the integrator or of the
figure layer, a new ledger claim), and review the diff of
``tests/baselines/`` (``git diff --stat tests/baselines``, the manifest's
numbers, the images) before committing it: regenerating to silence the gate
defeats it.
"""
from __future__ import annotations

import argparse
import json
import math
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .catalogue import CATALOGUE_PATH, REPO_ROOT, load_catalogue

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
    "PARAM_KEYS",
    "Failure",
    "GateResult",
    "Horizon",
    "predictability_horizon",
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
#: RMS tolerance of the drift render (0-255 scale).
PIXEL_RMS_TOL = 0.5
#: Ledger numbers: relative and absolute tolerance.
LEDGER_RTOL = 1e-6
LEDGER_ATOL = 1e-12
#: At most this many stored sample points per figure (plus the horizon point).
MAX_SAMPLES = 2000
#: Relative tolerance of the parameter comparison.
PARAM_RTOL = 1e-12
#: Invariant tolerances (see the module docstring).
R_RANGE_RTOL = 1e-6
E0_RTOL = 1e-12
DRIFT_RTOL = 1e-2
DRIFT_ATOL = 1e-14

GENERATED_DIR = REPO_ROOT / "book" / "generated"
BASELINE_DIR = REPO_ROOT / "tests" / "baselines"
REPORT_DIR = REPO_ROOT / "_build" / "drift-report"
LEDGER_NAME = "ledger.json"
MANIFEST_NAME = "manifest.json"
FORMAT = 1

#: The run parameters stored in a build npz (SI units, radians) and compared.
PARAM_KEYS = ("mu", "g", "r0", "rdot0", "theta0", "thetadot0", "t_max", "dt", "threshold")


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
    """

    failures: tuple
    figures: tuple
    ledger_checked: bool
    report_dir: Path | None
    seconds: float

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
        if self.ok:
            return head + "PASS"
        lines = [head + f"FAIL ({len(self.failures)} differences)"]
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
    """The run parameters of a catalogue entry as stored in a build npz (SI, radians)."""
    return {"mu": float(entry.mu), **{k: float(v) for k, v in entry.simulate_kwargs().items()}}


def predictability_horizon(entry, tol: float = HORIZON_TOL) -> Horizon:
    """Measure the predictability horizon of a catalogue entry with ``sam.simulate``.

    Parameters
    ----------
    entry : sam.catalogue.FigureEntry
    tol : float
        Divergence threshold in m (``r``) and rad (``theta``), ``> 0``.

    Returns
    -------
    Horizon
    """
    from .integrate import simulate
    from .report import agreement_time

    kw = entry.simulate_kwargs()
    full = simulate(entry.mu, **kw)
    half = simulate(entry.mu, **{**kw, "dt": kw["dt"] / 2})
    # the dt/2 run at the dt grid times: every second point
    n = min(len(full), (len(half) + 1) // 2)
    agree = [agreement_time(full.t[:n], getattr(full, k)[:n], getattr(half, k)[: 2 * n : 2], tol) for k in ("r", "theta")]
    diverged = [a for a in agree if a.diverged]
    if diverged:
        t = min(a.first_exceed for a in diverged)
        index = int(round(t / full.config.dt))
        return Horizon(float(full.t[index]), index, False, float(tol), half.status, float(half.t_end))
    return Horizon(float(full.t[n - 1]), n - 1, True, float(tol), half.status, float(half.t_end))


def invariants(data: dict) -> dict:
    """The whole-run invariants compared past the horizon.

    Parameters
    ----------
    data : dict
        A build npz's content (``t, r, rdot, theta, thetadot, status, t_end,
        mu, g``).

    Returns
    -------
    dict
        ``status, t_end, n_points, r_min, r_max, energy0, energy_drift,
        energy_final`` (relative energy errors: max and at the last point).
    """
    from .model import energy
    from .params import SAMParams

    state = np.vstack([np.asarray(data[k], dtype=float) for k in ("r", "rdot", "theta", "thetadot")])
    e = energy(state, SAMParams(float(data["mu"]), float(data["g"])))
    e0 = float(e[0])
    scale = abs(e0) if e0 != 0 else 1.0
    return {
        "status": str(data["status"]),
        "t_end": float(data["t_end"]),
        "n_points": int(len(data["t"])),
        "r_min": float(np.min(data["r"])),
        "r_max": float(np.max(data["r"])),
        "energy0": e0,
        "energy_drift": float(np.max(np.abs(e - e0)) / scale),
        "energy_final": float((e[-1] - e0) / scale),
    }


def _sample_indices(horizon_index: int) -> np.ndarray:
    stride = max(1, math.ceil((horizon_index + 1) / MAX_SAMPLES))
    idx = np.arange(0, horizon_index + 1, stride)
    if idx[-1] != horizon_index:
        idx = np.append(idx, horizon_index)
    return idx.astype(np.int64)


def _load_npz(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: (z[k].item() if z[k].ndim == 0 else z[k]) for k in z.files}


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
    for k in PARAM_KEYS:
        if k not in actual:
            diffs.append(f"{k} missing")
        elif not _close(float(actual[k]), float(expected[k]), PARAM_RTOL):
            diffs.append(f"{k} = {float(actual[k])!r} ({what} {float(expected[k])!r})")
    if diffs:
        return [Failure(fid, "parameters", f"the build's run parameters differ from the {what}: " + ", ".join(diffs))]
    return []


def _compare_arrays(fid: str, data: dict, base: dict, meta: dict) -> list:
    out = []
    t = np.asarray(data["t"], dtype=float)
    idx = np.asarray(base["index"])
    tb = np.asarray(base["t"], dtype=float)
    horizon = meta["horizon"]["time"]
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
        if bad.any():
            k = int(np.argmax(bad))
            out.append(
                Failure(
                    fid,
                    "arrays",
                    f"{name} differs from the baseline by up to {np.nanmax(d):.3g} {unit} "
                    f"(tolerance {tol:g}) before the predictability horizon {horizon:.3f} s; "
                    f"first beyond tolerance at t = {tt[k]:.4f} s",
                )
            )
    if t[-1] < tb[-1] - 0.5 * meta["params"]["dt"]:
        out.append(
            Failure(
                fid,
                "arrays",
                f"the build's run ends at t = {t[-1]:.4f} s, before the predictability horizon {horizon:.3f} s "
                f"(baseline reaches it)",
            )
        )
    return out


def _fragile_note(meta: dict, check: str) -> str:
    fr = meta.get("fragile", {}).get(check)
    if fr is None:
        return ""
    return f" [not robust across machines: a 1-ulp change of r0 already changes it ({fr}); on a new machine regenerate and review]"


def _compare_invariants(fid: str, data: dict, meta: dict) -> list:
    out = []
    inv, base = invariants(data), meta["invariants"]
    dt = meta["params"]["dt"]
    if inv["status"] != base["status"]:
        out.append(Failure(fid, "status", f"status {inv['status']!r} (baseline {base['status']!r})" + _fragile_note(meta, "status")))
    d = abs(inv["t_end"] - base["t_end"])
    if not d <= 0.5 * dt:
        out.append(
            Failure(
                fid,
                "t_end",
                f"t_end = {inv['t_end']:.4f} s (baseline {base['t_end']:.4f} s, |diff| = {d:.3g} s > dt/2 = {0.5 * dt:g} s)"
                + _fragile_note(meta, "t_end"),
            )
        )
    rscale = max(meta["params"]["r0"], base["r_max"])
    for k in ("r_min", "r_max"):
        d = abs(inv[k] - base[k])
        tol = R_RANGE_RTOL * rscale
        if not d <= tol:
            out.append(
                Failure(fid, k, f"{k} = {inv[k]:.7g} m (baseline {base[k]:.7g} m, |diff| = {d:.3g} m > {tol:.3g} m)" + _fragile_note(meta, k))
            )
    if not _close(inv["energy0"], base["energy0"], E0_RTOL):
        out.append(
            Failure(fid, "energy0", f"initial energy {inv['energy0']:.12g} J/kg (baseline {base['energy0']:.12g} J/kg)")
        )
    tol = DRIFT_RTOL * base["energy_drift"] + DRIFT_ATOL
    for k, what in (("energy_drift", "relative energy drift"), ("energy_final", "final relative energy error")):
        d = abs(inv[k] - base[k])
        if not d <= tol:
            out.append(
                Failure(fid, k, f"{what} {inv[k]:.4g} (baseline {base[k]:.4g}, |diff| = {d:.3g} > {tol:.3g})" + _fragile_note(meta, k))
            )
    return out


def _pixel_rms(expected: Path, actual: Path, workdir: Path):
    """RMS of two PNGs via ``compare_images`` (0 when identical), and the diff image path."""
    from matplotlib.testing.compare import compare_images
    from matplotlib.testing.exceptions import ImageComparisonFailure

    workdir.mkdir(parents=True, exist_ok=True)
    e, a = workdir / "expected.png", workdir / "actual.png"
    shutil.copyfile(expected, e)
    shutil.copyfile(actual, a)
    try:
        res = compare_images(str(e), str(a), tol=0, in_decorator=True)
    except ImageComparisonFailure as exc:  # e.g. different image sizes
        return math.inf, None, str(exc).splitlines()[0]
    if res is None:
        return 0.0, None, ""
    return float(res["rms"]), Path(res["diff"]), ""


def compare_run(fid: str, data: dict, png: Path | None, meta: dict, baseline_dir: Path, workdir: Path, *, params: bool = True) -> list:
    """Compare one figure's build outputs with its baseline.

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
    if str(data.get("figure_id", fid)) != fid:
        out.append(Failure(fid, "parameters", f"the npz is labelled figure_id {data.get('figure_id')!r}"))
    base = _load_npz(baseline_dir / f"{fid}.npz")
    out += _compare_arrays(fid, data, base, meta)
    out += _compare_invariants(fid, data, meta)
    tol = meta["tolerances"]["pixel_rms"]
    if meta["png"] is None:
        if png is not None and png.exists():
            out.append(Failure(fid, "pixels", "the build drew a figure; the baseline has none (overflow)"))
    elif png is None or not png.exists():
        out.append(Failure(fid, "missing", f"the drift render {png} is missing from the build"))
    else:
        rms, _diff, err = _pixel_rms(baseline_dir / meta["png"], png, workdir)
        if err:
            out.append(Failure(fid, "pixels", f"render not comparable with the baseline: {err}"))
        elif not rms <= tol:
            out.append(
                Failure(fid, "pixels", f"render differs from the baseline: RMS {rms:.3f} (tolerance {tol:g}, 0-255 scale)" + _fragile_note(meta, "pixels"))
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
        out[cid] = {"verdict": c.get("verdict"), "measured": dict(_flatten(c.get("measured") or {}))}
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
    return json.loads(path.read_text(encoding="utf-8"))


def _clear_report(report_dir: Path) -> None:
    """Remove a previous drift report (only a folder that holds one, or an empty one)."""
    if not report_dir.exists():
        return
    if not (report_dir / "report.txt").exists() and any(report_dir.iterdir()):
        raise ValueError(f"report: {report_dir} exists and is not a drift report; choose another --report folder")
    shutil.rmtree(report_dir)


def _write_report(report_dir: Path, failures: list, baselines: Path, manifest: dict, generated: Path) -> None:
    from matplotlib.testing.compare import compare_images

    _clear_report(report_dir)
    report_dir.mkdir(parents=True)
    for fid in sorted({f.figure_id for f in failures}):
        meta = manifest["figures"].get(fid)
        if meta is None or meta.get("png") is None:
            continue
        dest = report_dir / fid
        dest.mkdir()
        exp = baselines / meta["png"]
        act = generated / f"{fid}.drift.png"
        shutil.copyfile(exp, dest / "expected.png")
        if act.exists():
            shutil.copyfile(act, dest / "actual.png")
            try:
                res = compare_images(str(dest / "expected.png"), str(dest / "actual.png"), tol=0, in_decorator=True)
            except Exception:  # noqa: BLE001 - sizes differ: no diff image
                res = None
            if res is not None:
                Path(res["diff"]).rename(dest / "diff.png")
    lines = [str(f) for f in failures]
    (report_dir / "report.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")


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
    manifest = _read_manifest(baselines)
    entries = load_catalogue(catalogue)
    failures = []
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
            data = _load_npz(npz)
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
    return GateResult(tuple(failures), tuple(ids), ledger_checked, written, time.perf_counter() - t0)


# --------------------------------------------------------------------------
# regeneration
# --------------------------------------------------------------------------
def _git_commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=REPO_ROOT, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _fragility(entry, meta: dict, baselines: Path, workdir: Path) -> dict:
    """Checks that a 1-ulp change of r0 already fails, with their messages' magnitudes."""
    from .artifacts import write_artifacts
    from .integrate import simulate

    kw = entry.simulate_kwargs()
    kw["r0"] = float(np.nextafter(kw["r0"], math.inf))
    traj = simulate(entry.mu, **kw)
    paths = write_artifacts(traj, entry.id, workdir / "probe")
    data = _load_npz(paths["npz"])
    fails = compare_run(entry.id, data, paths["png"], meta, baselines, workdir / "cmp", params=False)
    out = {}
    for f in fails:
        msg = f.message.split(" [")[0]
        out.setdefault(f.check, msg)
    return out


def regenerate(generated=None, baselines=None, *, catalogue=None, log=print) -> dict:
    """Rewrite the baselines from the current build (``make baselines``).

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
        If a catalogue figure is missing from the build or its parameters are
        not the catalogue's (a stale build: run ``make book`` first).
    """
    import matplotlib
    import numba

    generated = Path(generated or GENERATED_DIR)
    baselines = Path(baselines or BASELINE_DIR)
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
    baselines.mkdir(parents=True, exist_ok=True)
    for p in list(baselines.glob("*.npz")) + list(baselines.glob("*.png")) + [baselines / LEDGER_NAME]:
        if p.exists():
            p.unlink()
    manifest = {
        "format": FORMAT,
        "generated_from": {
            "git_commit": _git_commit(),
            "numpy": np.__version__,
            "numba": numba.__version__,
            "matplotlib": matplotlib.__version__,
        },
        "tolerances": {
            "horizon_tol": HORIZON_TOL,
            "param_rtol": PARAM_RTOL,
            "r_range_rtol": R_RANGE_RTOL,
            "energy0_rtol": E0_RTOL,
            "energy_drift_rtol": DRIFT_RTOL,
            "energy_drift_atol": DRIFT_ATOL,
            "t_end": "dt/2",
            "ledger_rtol": LEDGER_RTOL,
            "ledger_atol": LEDGER_ATOL,
        },
        "ledger": False,
        "figures": {},
    }
    with tempfile.TemporaryDirectory(prefix="sam-baselines-") as tmp:
        for e in entries:
            data = _load_npz(generated / f"{e.id}.npz")
            hz = predictability_horizon(e)
            h_index = min(hz.index, len(data["t"]) - 1)
            idx = _sample_indices(h_index)
            np.savez_compressed(
                baselines / f"{e.id}.npz",
                index=idx,
                t=np.asarray(data["t"], dtype=float)[idx],
                r=np.asarray(data["r"], dtype=float)[idx],
                theta=np.asarray(data["theta"], dtype=float)[idx],
            )
            png = generated / f"{e.id}.drift.png"
            has_png = data["status"] != "overflow"
            if has_png:
                shutil.copyfile(png, baselines / f"{e.id}.png")
            meta = {
                "params": entry_params(e),
                "horizon": {
                    "time": float(data["t"][h_index]),
                    "index": int(h_index),
                    "full": bool(hz.full),
                    "tol": hz.tol,
                    "half_dt_status": hz.half_status,
                    "half_dt_t_end": hz.half_t_end,
                },
                "samples": int(len(idx)),
                "tolerances": {"array_atol": ARRAY_ATOL, "pixel_rms": PIXEL_RMS_TOL},
                "invariants": invariants(data),
                "png": f"{e.id}.png" if has_png else None,
                "fragile": {},
            }
            meta["fragile"] = _fragility(e, meta, baselines, Path(tmp) / e.id)
            manifest["figures"][e.id] = meta
            log(
                f"{e.id:22s} horizon {meta['horizon']['time']:8.3f} s{' (whole run)' if hz.full else ''}"
                f"  {meta['invariants']['status']:9s} t_end {meta['invariants']['t_end']:7.3f} s"
                f"  fragile: {', '.join(sorted(meta['fragile'])) or '-'}"
            )
    ledger = generated / LEDGER_NAME
    if ledger.exists():
        content = json.loads(ledger.read_text(encoding="utf-8"))
        _ledger_table(content)  # validates the format
        (baselines / LEDGER_NAME).write_text(json.dumps(content, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        manifest["ledger"] = True
        log(f"ledger: {len(content['claims'])} claims")
    else:
        log(f"ledger: {ledger} not found; the baselines have no ledger")
    (baselines / MANIFEST_NAME).write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    log(f"baselines written to {baselines}; review the diff (git diff --stat {baselines}) before committing")
    return manifest


# --------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------
def main(argv=None) -> int:
    """``python -m sam.drift``: run the gate (exit 1 on drift) or ``--regenerate``."""
    p = argparse.ArgumentParser(prog="python -m sam.drift", description=__doc__.split("\n")[0])
    p.add_argument("--generated", type=Path, default=GENERATED_DIR, help=f"build outputs (default {GENERATED_DIR})")
    p.add_argument("--baselines", type=Path, default=BASELINE_DIR, help=f"baselines (default {BASELINE_DIR})")
    p.add_argument("--catalogue", type=Path, default=CATALOGUE_PATH, help=f"figure catalogue (default {CATALOGUE_PATH})")
    p.add_argument("--report", type=Path, default=REPORT_DIR, help=f"failure images (default {REPORT_DIR})")
    p.add_argument("--no-ledger", action="store_true", help="do not check ledger.json")
    p.add_argument("--regenerate", action="store_true", help="rewrite the baselines from the build (make baselines)")
    args = p.parse_args(argv)
    try:
        if args.regenerate:
            regenerate(args.generated, args.baselines, catalogue=args.catalogue)
            return 0
        res = check(args.generated, args.baselines, catalogue=args.catalogue, report_dir=args.report, ledger=not args.no_ledger)
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(res.summary())
    return 0 if res.ok else 1


if __name__ == "__main__":
    sys.exit(main())
