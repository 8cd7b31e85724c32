"""The book's page helpers: a figure page's numbers and tables, and what every chapter shares.

A figure page: its notebook (``notebooks/trajectory.ipynb``) integrates one catalogue
entry twice, with the paper's RK4 (:func:`sam.simulate`) and with DOP853
(:func:`sam.simulate_reference`), and calls :func:`trajectory_report` for the
numbers it prints, glues and writes to ``<figure_id>.json``.

>>> import sam
>>> from sam.book.pages.report import trajectory_report
>>> kw = dict(theta0=1.0, t_max=2.0)
>>> rep = trajectory_report(sam.simulate(2.0, **kw), sam.simulate_reference(2.0, **kw))
>>> rep["status"]
'completed'

The agreement time is the first grid time at which the two integrations
differ by more than a stated tolerance, in ``r`` (m) or in ``theta`` (rad);
:data:`AGREEMENT_TOL` is the default. :func:`page_section` gives each result
section's glued values and table, :func:`validate_parameters` checks the
template's parameters, :func:`write_report` writes ``<figure_id>.json``.

Every chapter: :func:`say` (prose), :func:`markdown_table` and
:func:`show_table` (tables), :func:`fmt` (numbers), :func:`png_image` (a
figure drawn once). The provenance and conclusions pages:
:func:`package_versions`, :func:`npm_versions`, :func:`git_state`,
:func:`execution_rows`, :func:`load_reports`, :func:`outcome_rows`,
:func:`group_summary`.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from sam.core import runspec
from sam.core.params import RunSpec, check_finite

__all__ = [
    "AGREEMENT_TOL",
    "BOUND_RTOL",
    "PARAMETER_DOC",
    "MODEL_DOC",
    "validate_model",
    "Agreement",
    "agreement_time",
    "trajectory_agreement",
    "trajectory_report",
    "parameter_rows",
    "validate_parameters",
    "check_parameters",
    "markdown_table",
    "page_figure",
    "write_report",
    "report_path",
    "say",
    "show_table",
    "display_figures",
    "PAGE_SECTIONS",
    "page_section",
    "show_page_section",
    "fmt",
    "png_image",
    "package_versions",
    "all_package_versions",
    "npm_versions",
    "git_state",
    "execution_rows",
    "load_reports",
    "outcome_rows",
    "group_summary",
    "verdict_counts",
]

#: Default tolerance of the RK4 / DOP853 agreement (m for r, rad for theta).
AGREEMENT_TOL = 1e-6
#: Relative slack when comparing the largest radius with the energy bound:
#: the RK4 does not conserve energy exactly, so r_max may exceed the bound by
#: about the relative energy drift.
BOUND_RTOL = 1e-6

#: The notebook template's parameters: (name, unit, meaning): ``figure_id``, then
#: the run parameters of :mod:`sam.core.runspec` in the template's order, with their
#: display units. The template's ``parameters`` cell carries the same units as
#: comments (a test checks it).
PARAMETER_DOC = (("figure_id", "-", "catalogue id; names the output files"),) + tuple(
    (p.name, p.display_unit, p.meaning) for p in map(runspec.parameter, runspec.TEMPLATE_ORDER)
)

#: The figure template's model parameters (the catalogue's ``model:`` key and a model's extra parameters),
#: ``(name, unit, meaning)``; a page's parameter table shows them for a model other than the SAM.
MODEL_DOC = (
    ("model", "-", "the model integrated: sam (the paper's) or damped (linear damping on the string)"),
    ("gamma", "1/s", "damping rate of the string, >= 0 (model damped only)"),
)


def validate_model(model, **given) -> dict:
    """The figure template's ``model`` and its extra parameters ``given`` (``gamma=...``, as the template
    declares them); returns the model's extra parameters ``{name: value}`` (``{}`` for the SAM).

    Raises ``ValueError`` (one line) naming ``model`` and the allowed models, or the extra parameter: a value
    outside its range, or one the model does not have set to other than its default (``gamma`` with the SAM).
    """
    from sam.core.models import MU_MODELS, get_model

    if not isinstance(model, str) or model not in MU_MODELS:
        raise ValueError(f"model must be one of {', '.join(MU_MODELS)} (got {model!r})")
    the_model = get_model(model)
    own = dict(the_model.extra)
    for name, value in given.items():
        _number(name, value)
        if name not in own and value != 0:
            raise ValueError(f"{name} must be 0 with model {model!r} (got {value!r}): the model has no parameter "
                             f"{name!r}; allowed: {name} = 0, or a model that has it")
    extra = {k: given.get(k, default) for k, default in the_model.extra}
    the_model.params(1.0, runspec.G, **extra)  # the ranges, e.g. gamma >= 0, naming the parameter
    return extra


@dataclass(frozen=True)
class Agreement:
    """Where two sampled curves stop agreeing.

    Attributes
    ----------
    time : float
        Last common grid time up to which ``|a - b| <= tol`` holds at every
        grid point (the whole common span when ``diverged`` is False).
    diverged : bool
        True when some common grid point has ``|a - b| > tol`` (or a NaN).
    first_exceed : float
        Grid time of the first point with ``|a - b| > tol`` (NaN if none).
    max_diff : float
        Largest ``|a - b|`` over the points up to ``time``.
    tol : float
        The tolerance.
    span : float
        Last common grid time (both curves exist up to it).
    """

    time: float
    diverged: bool
    first_exceed: float
    max_diff: float
    tol: float
    span: float


def agreement_time(t, a, b, tol: float = AGREEMENT_TOL) -> Agreement:
    """First divergence of two curves sampled on the same grid ``t``.

    Parameters
    ----------
    t : array_like
        Common grid times (increasing); may be longer than ``a`` or ``b``.
    a, b : array_like
        Samples ``a[i]``, ``b[i]`` at ``t[i]``; compared over their common
        length ``n = min(len(a), len(b))``.
    tol : float
        Tolerance, ``> 0``.

    Returns
    -------
    Agreement

    Raises
    ------
    ValueError
        If ``tol`` is not a positive finite number or there is no common point.
    """
    tol_f = check_finite("tol", tol) if not isinstance(tol, float) else tol
    if not (math.isfinite(tol_f) and tol_f > 0):
        raise ValueError(f"tol must be > 0 and finite (got {tol!r}); allowed range: (0, inf)")
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    n = min(len(a), len(b), len(t))
    if n == 0:
        raise ValueError("agreement_time needs at least one common grid point (got an empty curve)")
    diff = np.abs(a[:n] - b[:n])
    bad = ~(diff <= tol_f)  # NaN counts as a disagreement
    if not bad.any():
        return Agreement(float(t[n - 1]), False, math.nan, float(diff.max()), tol_f, float(t[n - 1]))
    k = int(np.argmax(bad))
    if k == 0:
        return Agreement(float(t[0]), True, float(t[0]), math.nan, tol_f, float(t[n - 1]))
    return Agreement(float(t[k - 1]), True, float(t[k]), float(diff[:k].max()), tol_f, float(t[n - 1]))


def trajectory_agreement(traj, ref, tol: float = AGREEMENT_TOL) -> dict:
    """Agreement of two trajectories on the same grid, in ``r`` and in ``theta``.

    Returns ``{"r": Agreement, "theta": Agreement}``.

    Raises
    ------
    ValueError
        If the two trajectories are not on the same time grid.
    """
    n = min(len(traj.t), len(ref.t))
    if n and not np.array_equal(traj.t[:n], ref.t[:n]):
        raise ValueError("traj and ref must share the time grid (same dt); got different grids")
    return {
        "r": agreement_time(traj.t, traj.r, ref.r, tol),
        "theta": agreement_time(traj.t, traj.theta, ref.theta, tol),
    }


def _num(x: float):
    """A JSON-friendly float: ``None`` for inf/NaN."""
    x = float(x)
    return x if math.isfinite(x) else None


def trajectory_report(traj, ref, tol: float = AGREEMENT_TOL) -> dict:
    """The numbers of a figure page, as plain JSON-ready data.

    Parameters
    ----------
    traj : sam.Trajectory
        The paper's RK4 run (``sam.simulate``).
    ref : sam.Trajectory
        The DOP853 run of the same problem on the same grid
        (``sam.simulate_reference``).
    tol : float
        Agreement tolerance in m (r) and rad (theta).

    Returns
    -------
    dict
        ``status``, ``t_end`` (s), ``message`` (the paper's), ``n_points``,
        ``r_min``, ``r_max`` (m), ``energy_bound`` (m; ``None`` when energy
        does not bound r, i.e. mu <= 1), ``energy_bounded`` (bool),
        ``within_bound`` (``r_max <= bound (1 + max(BOUND_RTOL, drift))``;
        ``None`` when unbounded), ``energy_drift`` (relative),
        ``ref_status``, ``ref_t_end``, ``ref_energy_drift``,
        ``agreement_tol``, ``agreement_time`` (s, the smaller of the r and
        theta agreement times), ``agreement_time_r``, ``agreement_time_theta``,
        ``agreement_diverged`` (bool), ``agreement_span`` (s, last common time).
    """
    bound = traj.energy_bound()
    drift = traj.energy_drift()
    r_max = float(traj.r.max())
    bounded = math.isfinite(bound)
    slack = max(BOUND_RTOL, drift if math.isfinite(drift) else 0.0)
    within = bool(r_max <= bound * (1 + slack)) if bounded else None
    agr = trajectory_agreement(traj, ref, tol)
    a_r, a_th = agr["r"], agr["theta"]
    return {
        "status": traj.status,
        "t_end": float(traj.t_end),
        "message": traj.message,
        "n_points": int(len(traj)),
        "r_min": float(traj.r.min()),
        "r_max": r_max,
        "energy_bound": _num(bound),
        "energy_bounded": bounded,
        "within_bound": within,
        "energy_drift": _num(drift),
        "ref_status": ref.status,
        "ref_t_end": float(ref.t_end),
        "ref_energy_drift": _num(ref.energy_drift()),
        "agreement_tol": float(tol),
        "agreement_time": min(a_r.time, a_th.time),
        "agreement_time_r": a_r.time,
        "agreement_time_theta": a_th.time,
        "agreement_diverged": bool(a_r.diverged or a_th.diverged),
        "agreement_span": min(a_r.span, a_th.span),
    }


#: The result sections of a figure page (``notebooks/trajectory.ipynb``), in page order.
PAGE_SECTIONS = ("outcome", "radius", "energy", "agreement")


def page_section(section: str, rep: dict, dt: float) -> tuple[dict, str]:
    """The glued values and the Markdown table of one result section of a figure page.

    Parameters
    ----------
    section : {"outcome", "radius", "energy", "agreement"}
        Which section (:data:`PAGE_SECTIONS`).
    rep : dict
        The page's numbers, :func:`trajectory_report`.
    dt : float
        The RK4 step of the run, s (named in the energy table).

    Returns
    -------
    glued : dict
        ``{name: value}`` in the order the page glues them under ``<figure_id>/<name>``
        (read by the gallery); a value that is Markdown text is an ``IPython.display.Markdown``.
    table : str
        The section's Markdown table.
    """
    from IPython.display import Markdown

    if section == "outcome":
        return ({"status": rep["status"], "t_end": rep["t_end"], "message": Markdown(rep["message"])},
                markdown_table(["quantity", "value"],
                               [("status", f"`{rep['status']}`"), ("time reached t_end", f"{rep['t_end']:.3f} s"),
                                ("grid points computed", f"{rep['n_points']:,}"),
                                ("the paper's message (as printed)", f"`{rep['message']}`")]))
    if section == "radius":
        bound_txt = (f"{rep['energy_bound']:.6g} m" if rep["energy_bounded"]
                     else "none ($\\mu \\le 1$: energy does not bound $r$)")
        within_txt = {True: "yes", False: "**no**", None: "not applicable"}[rep["within_bound"]]
        return ({"r_min": rep["r_min"], "r_max": rep["r_max"], "energy_bound": Markdown(bound_txt)},
                markdown_table(["quantity", "value"],
                               [("smallest r", f"{rep['r_min']:.6g} m"), ("largest r", f"{rep['r_max']:.6g} m"),
                                ("energy bound on r", bound_txt), ("largest r within the bound", within_txt)]))
    if section == "energy":
        return ({"energy_drift": rep["energy_drift"]},
                markdown_table(["integrator", "relative energy drift"],
                               [("paper's RK4, dt = %g s" % dt, fmt(rep["energy_drift"], ".3e")),
                                ("DOP853 (rtol = atol = 1e-12)", fmt(rep["ref_energy_drift"], ".3e"))]))
    if section == "agreement":
        verdict = ("the runs differ by more than the tolerance from t = %.3f s on" % rep["agreement_time"]
                   if rep["agreement_diverged"] else "the runs agree within the tolerance over the whole common span")
        return ({"agreement_time": rep["agreement_time"], "agreement_tol": rep["agreement_tol"]},
                markdown_table(["quantity", "value"],
                               [("tolerance", f"{rep['agreement_tol']:g} (m for r, rad for theta)"),
                                ("DOP853 outcome at this one tolerance (the robustness table above gives the "
                                 "ladder of four and the orbit's answer)",
                                 f"{rep['ref_status']}, t_end = {rep['ref_t_end']:.3f} s"),
                                ("agreement time in r", f"{rep['agreement_time_r']:.3f} s"),
                                ("agreement time in theta", f"{rep['agreement_time_theta']:.3f} s"),
                                ("common span of both runs", f"{rep['agreement_span']:.3f} s"),
                                ("verdict", verdict)]))
    raise ValueError(f"section must be one of {', '.join(PAGE_SECTIONS)} (got {section!r})")


def show_page_section(figure_id: str, section: str, rep: dict, dt: float) -> None:
    """In the figure page's notebook: glue the values of ``section`` under ``<figure_id>/<name>``
    and display its table (:func:`page_section`)."""
    from myst_nb import glue

    glued, table = page_section(section, rep, dt)
    for name, value in glued.items():
        glue(f"{figure_id}/{name}", value, display=False)
    say(table)


def parameter_rows(params: dict) -> list[tuple]:
    """Rows ``(name, value, unit, meaning)`` of the parameter table of a page.

    ``params`` maps the template's parameter names to values; names not in
    :data:`PARAMETER_DOC` raise ``ValueError``, missing ones are skipped.
    """
    doc = PARAMETER_DOC + MODEL_DOC
    known = {name for name, _, _ in doc}
    unknown = sorted(set(params) - known)
    if unknown:
        raise ValueError(f"unknown parameters {unknown}; allowed: {[n for n, _, _ in doc]}")
    shown = {"m/s^2": "m/s\u00b2"}  # the unit as printed (the command line's help writes m/s^2)
    return [(name, params[name], shown.get(unit, unit), meaning) for name, unit, meaning in doc
            if name in params]


#: Names an IPython kernel puts in a notebook's namespace itself: not parameters.
_KERNEL_NAMES = frozenset({"In", "Out", "get_ipython", "exit", "quit", "open"})
#: The types of the values papermill injects (``-p``: numbers, text, booleans; ``-y``: also lists,
#: mappings and null): a global of another type (a module, a function, a path) is not a parameter.
_INJECTED_TYPES = (bool, int, float, str, list, dict, type(None))


def check_parameters(namespace) -> dict:
    """The one check of every notebook template's parameters, called first in its first code cell
    as ``check_parameters(globals())``; returns ``{name: value}`` of the declared parameters.

    The declared parameters are the annotated names of the template's ``parameters`` cell
    (``mu: float = 0.9``: ``namespace["__annotations__"]``); papermill's injected-parameters cell
    (after it, or first in a template without one) assigns plain names. So:

    * a parameter the template does not declare (``papermill ... -p mu_typo 3.3``, which papermill
      itself only warns about and then runs the defaults) raises ``ValueError`` naming it and the
      declared ones;
    * a parameter declared ``float`` or ``int`` must be a number, a boolean and a string refused
      (:func:`sam.core.runspec.check_number`: the API's and the catalogue's check); one declared
      ``list`` must be a list. The ranges are the template's own checks, after this one.

    In a kernel it also sets one-line tracebacks (IPython's ``Minimal`` mode), so the refusal, and any
    later error of the template, is one line naming what is wrong rather than a stack of library frames.

    Raises ``ValueError`` (one line) naming the parameter.
    """
    try:
        from IPython import get_ipython

        shell = get_ipython()
    except ImportError:  # pragma: no cover - IPython is a pinned dependency
        shell = None
    if shell is not None and hasattr(shell, "InteractiveTB"):
        shell.InteractiveTB.set_mode("Minimal")
    declared = dict(namespace.get("__annotations__") or {})
    unknown = sorted(n for n, v in namespace.items()
                     if not n.startswith("_") and n not in _KERNEL_NAMES and n not in declared
                     and isinstance(v, _INJECTED_TYPES))
    if unknown:
        allowed = ", ".join(declared) if declared else "none (this template takes no parameters)"
        raise ValueError(f"unknown parameter{'s' if len(unknown) > 1 else ''} {', '.join(unknown)}: "
                         f"not declared by this template's parameters cell; declared: {allowed}")
    values = {}
    for name, kind in declared.items():
        if name not in namespace:
            continue
        value = values[name] = namespace[name]
        if kind in (float, int, "float", "int"):
            try:
                runspec.check_number(name, value)
            except ValueError as exc:
                raise ValueError(f"{exc}; e.g. papermill ... -p {name} 2") from None
        elif kind in (list, "list") and not isinstance(value, list):
            raise ValueError(f"{name} must be a list (got {value!r}, a {type(value).__name__}); "
                             f"e.g. papermill ... -y '{name}: [1, 2]'")
    return values


def validate_parameters(figure_id, mu, theta0, r0, rdot0, thetadot0, t_max, dt, threshold, g) -> dict:
    """Check the template's parameters; return ``sam.simulate`` keyword arguments.

    Angles in degrees (as in the template) are converted to radians. Raises
    ``ValueError`` naming the first bad parameter and its allowed range. A
    number parameter must be an ``int`` or ``float`` (numpy's too): a boolean
    (``papermill -p mu True`` would otherwise run mu = 1) or a string
    (``-r mu 2.5``) is refused, as is a ``figure_id`` that is not a string.
    """
    from sam.book.gate.artifacts import artifact_paths

    if not isinstance(figure_id, str):
        raise ValueError(f"figure_id must be a string (got {figure_id!r}, {type(figure_id).__name__})")
    artifact_paths(figure_id, ".")  # validates figure_id (it names files)
    values = dict(mu=mu, theta0=theta0, r0=r0, rdot0=rdot0, thetadot0=thetadot0, t_max=t_max, dt=dt,
                  threshold=threshold, g=g)
    for name, value in values.items():
        _number(name, value)
    for name in ("theta0", "thetadot0"):  # finite before the conversion to radians
        check_finite(name, values[name])
    kwargs = runspec.si_kwargs(values)
    RunSpec(mu=mu, **kwargs)
    return kwargs


def _number(name: str, value) -> None:
    """Refuse anything but a real number (``bool`` and ``str`` included), naming the parameter."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        unit = {n: u for n, u, _ in PARAMETER_DOC}.get(name, "")
        raise ValueError(
            f"{name} must be a number{f' in {unit}' if unit not in ('', '-') else ''} "
            f"(got {value!r}, a {type(value).__name__}); e.g. papermill ... -p {name} 2.5"
        )


def fmt(x, spec: str = ".4g") -> str:
    """``format(x, spec)``, or ``"n/a"`` for ``None`` and a non-finite float: the chapters' one number formatter."""
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def markdown_table(headers, rows) -> str:
    """A Markdown (GFM) table; cells are formatted with ``str`` and ``|`` escaped."""
    def cell(x):
        return str(x).replace("|", "\\|").replace("\n", " ")

    lines = ["| " + " | ".join(cell(h) for h in headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def page_figure(traj, solid_until=None):
    """The figure of a page: the paper's polar figure with what the reader may trust drawn on it
    (:func:`sam.core.figures.trust_figure`: solid up to ``solid_until`` s, faded after, the energy bound, units), or
    for an ``"overflow"`` run (which the paper refuses to draw) an empty polar axes with the paper's message, so a
    page always has an image."""
    from sam.core.figures import trust_figure

    if traj.status != "overflow":
        return trust_figure(traj, solid_until=solid_until)
    import textwrap

    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.4, 4.8), dpi=100)
    ax = fig.add_subplot(111, projection="polar")
    ax.set_theta_zero_location("S")
    ax.set_yticklabels([])
    ax.set_title("\n".join(textwrap.wrap("No figure: " + traj.message, 60)), fontsize=9)
    return fig


def report_path(figure_id: str, outdir):
    """``<outdir>/<figure_id>.json``, the path :func:`write_report` writes."""
    from pathlib import Path

    from sam.book.gate.artifacts import artifact_paths

    artifact_paths(figure_id, outdir)  # validates the id
    return Path(outdir) / f"{figure_id}.json"


def write_report(report: dict, figure_id: str, outdir, parameters: dict | None = None):
    """Write ``report`` (from :func:`trajectory_report`) to ``<outdir>/<figure_id>.json``.

    The file holds ``{"figure_id", "parameters", "report"}``, with keys sorted,
    so the same run gives the same bytes. Returns the path.
    """
    import json
    from pathlib import Path

    path = report_path(figure_id, outdir)
    Path(outdir).mkdir(parents=True, exist_ok=True)
    data = {"figure_id": figure_id, "parameters": parameters or {}, "report": report}
    from sam.core.atomicio import write_text

    write_text(path, json.dumps(data, indent=1, sort_keys=True, allow_nan=False) + "\n")
    return path


# -- provenance ----------------------------------------------------------------
#: Python distributions listed first on the provenance page.
KEY_PACKAGES = (
    "numpy", "scipy", "numba", "llvmlite", "matplotlib", "sympy", "PyYAML", "papermill", "nbclient",
    "ipykernel", "ipywidgets", "jupyter-book", "myst-nb", "Sphinx", "sphinx-book-theme",
)
#: npm packages whose files the book serves (package.json).
KEY_NPM = ("mathjax", "requirejs", "@jupyter-widgets/html-manager")


def package_versions(names=KEY_PACKAGES) -> list[tuple[str, str]]:
    """``(name, installed version)`` for each distribution (``"not installed"`` if absent)."""
    from importlib import metadata

    rows = []
    for n in names:
        try:
            rows.append((n, metadata.version(n)))
        except metadata.PackageNotFoundError:
            rows.append((n, "not installed"))
    return rows


def all_package_versions() -> list[tuple[str, str]]:
    """Every installed distribution, sorted by lower-case name."""
    from importlib import metadata

    seen = {}
    for d in metadata.distributions():
        name = d.metadata["Name"]
        if name:
            seen.setdefault(name.lower(), (name, d.version))
    return [seen[k] for k in sorted(seen)]


def npm_versions(lock_path, names=KEY_NPM) -> list[tuple[str, str]]:
    """Versions of npm packages recorded in ``package-lock.json`` (lockfile v2/v3)."""
    import json
    from pathlib import Path

    data = json.loads(Path(lock_path).read_text(encoding="utf-8"))
    pkgs = data.get("packages", {})
    return [(n, pkgs.get(f"node_modules/{n}", {}).get("version", "not in lock file")) for n in names]


def git_state(repo) -> dict:
    """``{"commit", "dirty"}`` of the checkout at ``repo`` (``"unknown"`` without git).

    ``dirty`` lists tracked files with uncommitted changes (build outputs are
    git-ignored, so they do not count).
    """
    import subprocess

    def run(*cmd):
        try:
            out = subprocess.run(["git", *cmd], cwd=repo, capture_output=True, text=True, timeout=10)
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout if out.returncode == 0 else None

    commit = (run("rev-parse", "HEAD") or "unknown").strip()
    status = run("status", "--porcelain", "--untracked-files=no") or ""
    dirty = sorted(line[3:] for line in status.splitlines() if line.strip())
    return {"commit": commit, "dirty": dirty}


def execution_rows(provenance: dict) -> list[tuple]:
    """Rows ``(notebook, kind, seconds, executed_at)`` from ``provenance.json``,
    figures first then chapters, in the order they were recorded."""
    nbs = provenance.get("notebooks", {})
    order = {"figure": 0, "chapter": 1, "final": 2}
    items = sorted(nbs.items(), key=lambda kv: (order.get(kv[1].get("kind"), 3), kv[1].get("executed_at", ""), kv[0]))
    return [(name, v.get("kind", "?"), float(v.get("seconds", math.nan)), v.get("executed_at", "?")) for name, v in items]


# -- conclusions ---------------------------------------------------------------
def load_reports(outdir, entries) -> dict:
    """``{figure_id: report dict}`` read from ``<outdir>/<id>.json`` for each entry.

    Raises ``FileNotFoundError`` naming the first missing report (the figure
    notebooks must run before the chapters that summarise them).
    """
    import json

    out = {}
    for e in entries:
        path = report_path(e.id, outdir)
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: execute the figure notebook {e.id!r} first")
        out[e.id] = json.loads(path.read_text(encoding="utf-8"))["report"]
    return out


def outcome_rows(entries, reports: dict) -> list[dict]:
    """Per figure: id, group, RK4 and DOP853 outcome, whether they match, the
    agreement time as a fraction of the time reached, bound respected."""
    rows = []
    for e in entries:
        rep = reports[e.id]
        span = rep["agreement_span"]
        rows.append({
            "id": e.id,
            "group": e.group,
            "status": rep["status"],
            "ref_status": rep["ref_status"],
            "same_outcome": rep["status"] == rep["ref_status"],
            "t_end": rep["t_end"],
            "ref_t_end": rep["ref_t_end"],
            "agreement_time": rep["agreement_time"],
            "agrees_throughout": not rep["agreement_diverged"],
            "agreement_fraction": rep["agreement_time"] / span if span > 0 else 1.0,
            "within_bound": rep["within_bound"],
        })
    return rows


def group_summary(rows: list[dict], groups: dict) -> list[tuple]:
    """Rows ``(group title, n, completed, singular, overflow, same outcome under
    DOP853, agree within tolerance throughout, within energy bound / bounded)``."""
    out = []
    for gid, g in groups.items():
        rs = [r for r in rows if r["group"] == gid]
        if not rs:
            continue
        bounded = [r for r in rs if r["within_bound"] is not None]
        out.append((
            g.title,
            len(rs),
            sum(r["status"] == "completed" for r in rs),
            sum(r["status"] == "singular" for r in rs),
            sum(r["status"] == "overflow" for r in rs),
            sum(r["same_outcome"] for r in rs),
            sum(r["agrees_throughout"] for r in rs),
            f"{sum(bool(r['within_bound']) for r in bounded)}/{len(bounded)}",
        ))
    return out


def verdict_counts(ledger) -> dict:
    """Count the ``verdict`` values of a claims ledger.

    Accepts a list of claim dicts, or a dict holding such a list under
    ``"claims"``; each claim needs a ``"verdict"`` (``ValueError`` otherwise).
    """
    claims = ledger.get("claims", ledger) if isinstance(ledger, dict) else ledger
    if isinstance(claims, dict):
        claims = list(claims.values())
    counts: dict = {}
    for i, c in enumerate(claims):
        if not isinstance(c, dict) or "verdict" not in c:
            raise ValueError(f"ledger claim {i} has no 'verdict': {c!r}")
        counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
    return dict(sorted(counts.items()))


def png_image(fig):
    """``fig`` as a PNG image output (``IPython.display.Image``), drawn once with its own margins.

    The inline backend draws a figure twice to crop it to its tight bounding
    box; a figure that sets its margins itself (like the thumbnail grids of
    :mod:`sam.book.pages.periodicfigures`) needs one draw only.
    """
    import io

    from IPython.display import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return Image(data=buf.getvalue(), format="png")


#: A number in e-notation as Python prints it: ``1e-09``, ``6.555e-06``, ``+2.1e+03`` (a sign or a decimal point
#: required, so that a commit id such as ``12e45`` is never read as one).
_E_NUMBER = re.compile(r"(?<![\w.])([+-]?\d+(?:\.\d+)?)e([+-]\d+|\d+(?=\b))(?![\w.])")
#: What :func:`typeset_numbers` leaves alone: code blocks (not a directive's fence, whose content is prose), inline
#: code, link targets, maths already typeset.
_PROTECTED = re.compile(r"^(`{3,}|~{3,})(?!\{)[^\n]*\n.*?^\1[ \t]*$|(`+)[^`\n]+?\2|\]\([^)]*\)|\$\$.*?\$\$"
                        r"|\$[^$\n]+\$", re.S | re.M)


def _power(m, in_math: bool) -> str:
    mant, exp = m.group(1), int(m.group(2))
    sign = "-" if mant.startswith("-") else ""
    mant = mant.lstrip("+-")
    tex = f"10^{{{exp}}}" if float(mant) == 1.0 else f"{mant} \\times 10^{{{exp}}}"
    tex = sign + tex
    return tex if in_math else f"${tex}$"


def typeset_numbers(text: str) -> str:
    """``text`` (Markdown) with every number in e-notation written ``m × 10^n`` in MathJax (``1e-09`` is
    ``$10^{-9}$``, ``6.555e-06`` is ``$6.555 \\times 10^{-6}$``), inside maths too; code spans and link
    targets are left as they are.

    >>> print(typeset_numbers("residual 7.83e-09, `1e-3`, $r (1 + 1e-09)$"))
    residual $7.83 \\times 10^{-9}$, `1e-3`, $r (1 + 10^{-9})$
    """
    out, pos = [], 0
    for m in _PROTECTED.finditer(text):
        out.append(_E_NUMBER.sub(lambda n: _power(n, False), text[pos:m.start()]))
        seg = m.group(0)
        out.append(_E_NUMBER.sub(lambda n: _power(n, True), seg) if seg.startswith("$") else seg)
        pos = m.end()
    out.append(_E_NUMBER.sub(lambda n: _power(n, False), text[pos:]))
    return "".join(out)


def sci_md(x: float, digits: int = 1):
    """``x`` in e-notation with ``digits`` decimals, typeset (:func:`typeset_numbers`), as an
    ``IPython.display.Markdown`` to glue and paste with ``{glue:md}`key:myst```."""
    from IPython.display import Markdown

    return Markdown(typeset_numbers(f"{float(x):.{digits}e}"))


def cut(text: str, n: int, tail: str = " ...") -> str:
    """``text`` shortened at a word to at most about ``n`` characters plus ``tail``, never inside a ``$...$``
    formula (the cut moves back before an unclosed one)."""
    if len(text) <= n:
        return text
    kept = text[: max(1, n - len(tail))].rsplit(" ", 1)[0]
    if kept.count("$") % 2:
        kept = kept[: kept.rfind("$")].rstrip()
    return kept.rstrip(",;:") + tail


def say(text) -> None:
    """Display ``text`` as Markdown in a notebook (the chapters' one way to print prose), its e-notation numbers
    typeset (:func:`typeset_numbers`)."""
    from IPython.display import Markdown, display

    display(Markdown(typeset_numbers(text) if isinstance(text, str) else text))


def display_figures(figs) -> None:
    """Display each figure of ``figs`` in the notebook, closing it once shown (the chapters' figure loops)."""
    import matplotlib.pyplot as plt
    from IPython.display import display

    for fig in figs:
        display(fig)
        plt.close(fig)


def show_table(headers, rows) -> None:
    """Display a Markdown table in a notebook (:func:`markdown_table` shown by :func:`say`)."""
    say(markdown_table(headers, rows))
