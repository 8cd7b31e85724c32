"""The figure page (``notebooks/trajectory.ipynb``, one per catalogue entry): its numbers, tables and checks.

A figure page integrates one catalogue entry twice, with the paper's RK4 (:func:`sam.simulate`) and with
DOP853 (:func:`sam.simulate_reference`), and calls :func:`trajectory_report` for the numbers it prints,
glues and writes to ``<figure_id>.json``.

>>> import sam
>>> from sam.book.chapters.trajectory import trajectory_report
>>> kw = dict(theta0=1.0, t_max=2.0)
>>> rep = trajectory_report(sam.simulate(2.0, **kw), sam.simulate_reference(2.0, **kw))
>>> rep["status"]
'completed'

The agreement time is the first grid time at which the two integrations
differ by more than a stated tolerance, in ``r`` (m) or in ``theta`` (rad);
:data:`AGREEMENT_TOL` is the default. :func:`page_section` gives each result
section's glued values and table, :func:`validate_parameters` checks the
template's parameters, :func:`write_report` writes ``<figure_id>.json``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sam.analysis.vocabulary import PER_SECOND
from sam.book.pages.report import fmt, length, markdown_table, report_path, say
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
    "PAGE_SECTIONS",
    "page_section",
    "beyond_start",
    "radius_per_pixel",
    "excess_note",
    "dissipates",
    "show_page_section",
    "parameter_rows",
    "PARAMETER_HEADERS",
    "SYMBOLS",
    "UNITS_SHOWN",
    "validate_parameters",
    "page_figure",
    "write_report",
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
    ("gamma", "1/s", "damping rate of the string, at least 0 (model damped only)"),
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
            raise ValueError(
                f"{name} must be 0 with model {model!r} (got {value!r}): the model has no parameter "
                f"{name!r}; allowed: {name} = 0, or a model that has it"
            )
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


def beyond_start(r_max: float, r0: float) -> str:
    """How far the largest radius of a run lies beyond its start ``r0`` (the paper reads "the radius is equal to or
    less than one radius unit" from its figures): the excess in mm (three significant digits, as the page's
    largest $r$ is given to the tenth of a millimetre: 1.3480 m exceeds 1 m by 348 mm, not "350"; half a millimetre,
    a fraction of a line's width on the figure, is still read), or that it does not exceed the start
    by the one criterion of the ledger and the atlas (:func:`sam.analysis.classify.within_radius`: round-off only).

    >>> beyond_start(1.000512, 1.0), beyond_start(1.0, 1.0), beyond_start(2.5, 1.0)
    ('exceeds $r_0$ by 0.512 mm', 'does not exceed $r_0$ beyond round-off', 'exceeds $r_0$ by 1.5 m')
    """
    from sam.analysis.classify import within_radius

    excess = r_max - r0
    if within_radius(r_max, r0):
        return "does not exceed $r_0$ beyond round-off"
    if excess < 1.0:
        return f"exceeds $r_0$ by {fmt(excess * 1e3, '.3g')} mm"
    return f"exceeds $r_0$ by {fmt(excess, '.3g')} m"


def radius_per_pixel(fig) -> float:
    """The radius (m) one pixel of ``fig``'s image spans along its radius axis: the top of the polar plot's radius
    axis over its length in pixels at the figure's dpi (the page's image is printed at that dpi, cropped, never
    scaled); NaN for a figure without a polar axes with a positive radius (the page of an overflow run)."""
    ax = next((a for a in fig.axes if a.name == "polar"), None)
    if ax is None:
        return math.nan
    r_top = float(ax.get_rmax())
    centre, edge = ax.transData.transform([(0.0, 0.0), (0.0, r_top)])
    pixels = float(np.hypot(*(edge - centre)))
    return r_top / pixels if r_top > 0 and pixels > 0 else math.nan


def excess_note(r_max: float, r0: float, per_pixel: float) -> str | None:
    """How large the excess of the largest radius over the start ``r0`` is, for a reader of the figure: against
    ``r0`` (a percentage) and against one pixel of the figure's radius axis (``per_pixel``, m:
    :func:`radius_per_pixel`); ``None`` when the radius does not exceed the start beyond round-off
    (:func:`beyond_start`).

    >>> print(*excess_note(1.000512, 1.0, 0.0029).split(": "), sep="; ")
    Its largest radius exceeds $r_0$ by 0.512 mm, 0.0512% of $r_0$; less than one pixel of the figure below, whose \
pixel spans 2.9 mm of radius, so the figure cannot show the excess.
    >>> excess_note(1.0209, 1.0, 0.0029).split(": ")[1]
    '7.2 pixels of the figure below, whose pixel spans 2.9 mm of radius.'
    """
    from sam.analysis.classify import within_radius

    if within_radius(r_max, r0):
        return None
    excess = r_max - r0
    head = f"Its largest radius {beyond_start(r_max, r0)}, {fmt(100 * excess / r0, '.3g')}% of $r_0$"
    if not (math.isfinite(per_pixel) and per_pixel > 0):
        return head + "."
    span = f"whose pixel spans {fmt(per_pixel * 1e3, '.2g')} mm of radius"
    if excess < per_pixel:
        return f"{head}: less than one pixel of the figure below, {span}, so the figure cannot show the excess."
    return f"{head}: {fmt(excess / per_pixel, '.2g')} pixels of the figure below, {span}."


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
        ``r0`` (m, the start), ``r_min``, ``r_max`` (m), ``energy_bound`` (m; ``None`` when energy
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
        "r0": float(traj.r[0]),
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


def _ran(status: str, t_end: float, t_max: float | None) -> str:
    """How far a run of ``status`` went, from its status and end time: a completed run (its whole grid, which ends
    one step before ``t_max``) ran the full ``t_max``; any other run ran to ``t_end``.

    >>> _ran("completed", 79.999, 80.0), _ran("singular", 35.204, 80.0)
    ('completed: ran the full $t_{\\\\max}$ = 80 s (its last step at 79.999 s)', 'singular, ran to 35.204 s')
    """
    if status == "completed" and t_max is not None:
        return f"completed: ran the full $t_{{\\max}}$ = {fmt(t_max, 'g')} s (its last step at {t_end:.3f} s)"
    return f"{status}, ran to {t_end:.3f} s"


def dissipates(traj) -> bool:
    """Whether the run's model takes energy out of it (:attr:`sam.core.models.Model.dissipates`: the damped SAM with
    ``gamma > 0``): its page then says that the energy's change is the energy lost, not an integrator's error."""
    from sam.core.models import model_of

    return model_of(traj).dissipating(traj.params)


def page_section(
    section: str, rep: dict, dt: float, t_max: float | None = None, *, dissipating: bool = False
) -> tuple[dict, str]:
    """The glued values and the Markdown table of one result section of a figure page.

    Parameters
    ----------
    section : {"outcome", "radius", "energy", "agreement"}
        Which section (:data:`PAGE_SECTIONS`).
    rep : dict
        The page's numbers, :func:`trajectory_report`.
    dt : float
        The RK4 step of the run, s (named in the energy table).
    t_max : float, optional
        The run's requested end time, s: a completed run says it ran it in full.
    dissipating : bool, default False
        The run's model takes energy out of it (:func:`dissipates`): the energy section calls the change the energy
        lost and the radius section says why the bound of a release from rest still holds.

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
        return (
            {"status": rep["status"], "t_end": rep["t_end"], "message": Markdown(rep["message"])},
            markdown_table(
                ["quantity", "value"],
                [
                    ("status", f"`{rep['status']}`"),
                    (
                        "time reached (the last point of the time grid the run computed)",
                        _ran(rep["status"], rep["t_end"], t_max).split(", ran to ")[-1],
                    ),
                    ("grid points computed", f"{rep['n_points']:,}"),
                    ("the paper's message (as printed)", f"`{rep['message']}`"),
                ],
            ),
        )
    if section == "radius":
        bound_txt = (
            f"{length(rep['energy_bound'])} m"
            if rep["energy_bounded"]
            else "none ($\\mu \\le 1$: energy does not bound $r$)"
        )
        within_txt = {True: "yes", False: "**no**", None: "not applicable"}[rep["within_bound"]]
        table = markdown_table(
            ["quantity", "value"],
            [
                ("smallest $r$", f"{length(rep['r_min'])} m"),
                ("largest $r$", f"{length(rep['r_max'])} m"),
                ("largest $r$ against the start $r_0$", beyond_start(rep["r_max"], rep["r0"])),
                ("energy bound on $r$", bound_txt),
                ("largest $r$ within the bound", within_txt),
            ],
        )
        if dissipating:
            table += (
                "\n\nThis model's energy is not conserved: the string's friction takes energy out of the run "
                "($dE/dt = -\\gamma \\dot r^2 \\le 0$), so the energy only falls and the bound of a release from "
                "rest still holds."
            )
        return {"r_min": rep["r_min"], "r_max": rep["r_max"], "energy_bound": Markdown(bound_txt)}, table
    if section == "energy":
        table = markdown_table(
            ["integrator", "relative energy change" if dissipating else "relative energy drift"],
            [
                ("paper's RK4, dt = %g s" % dt, fmt(rep["energy_drift"], ".3e")),
                ("DOP853 (rtol = atol = 1e-12)", fmt(rep["ref_energy_drift"], ".3e")),
            ],
        )
        if dissipating:
            gap = abs(rep["energy_drift"] - rep["ref_energy_drift"])
            table += (
                f"\n\nThe string's friction takes energy out of this run: the change, "
                f"{100 * rep['energy_drift']:.1f}%, is the energy the damping removed, not an integrator's "
                f"error; the two integrators agree on it to {fmt(gap, '.1e')}."
            )
        return {"energy_drift": rep["energy_drift"]}, table
    if section == "agreement":
        from sam.book.pages import numberformat as NF

        # the tolerance this check applied, named in its verdict (the figure's own tolerance is the robustness table's)
        tol = f"{NF.mathjax(rep['agreement_tol'], 1)} (m in $r$, rad in $\\theta$)"
        verdict = (
            f"from $t$ = {rep['agreement_time']:.3f} s on, RK4 and DOP853 differ by more than this check's "
            f"tolerance, {tol}"
            if rep["agreement_diverged"]
            else f"RK4 and DOP853 stay within this check's tolerance, {tol}, over the whole common span"
        )
        return (
            {"agreement_time": rep["agreement_time"], "agreement_tol": rep["agreement_tol"]},
            markdown_table(
                ["quantity", "value"],
                [
                    ("tolerance", f"{rep['agreement_tol']:g} (m for $r$, rad for $\\theta$)"),
                    (
                        "DOP853 outcome at this one tolerance (the robustness table above gives the "
                        "ladder of four and the orbit's answer)",
                        _ran(rep["ref_status"], rep["ref_t_end"], t_max),
                    ),
                    # not "agree": the time the paper's curve can be trusted is the figure's (robustness table)
                    ("RK4 within the tolerance of DOP853 in $r$ up to", f"{rep['agreement_time_r']:.3f} s"),
                    ("RK4 within the tolerance of DOP853 in $\\theta$ up to", f"{rep['agreement_time_theta']:.3f} s"),
                    ("common span of both runs", f"{rep['agreement_span']:.3f} s"),
                    ("verdict", verdict),
                ],
            ),
        )
    raise ValueError(f"section must be one of {', '.join(PAGE_SECTIONS)} (got {section!r})")


def show_page_section(
    figure_id: str, section: str, rep: dict, dt: float, t_max: float | None = None, *, dissipating: bool = False
) -> None:
    """In the figure page's notebook: glue the values of ``section`` under ``<figure_id>/<name>``
    and display its table (:func:`page_section`)."""
    from myst_nb import glue

    glued, table = page_section(section, rep, dt, t_max, dissipating=dissipating)
    for name, value in glued.items():
        glue(f"{figure_id}/{name}", value, display=False)
    say(table)


#: How a page writes a parameter for its reader (MathJax); a parameter not listed here is shown by its name.
SYMBOLS = {
    "figure_id": "figure",
    "mu": "$\\mu$",
    "theta0": "$\\theta_0$",
    "r0": "$r_0$",
    "rdot0": "$\\dot r_0$",
    "thetadot0": "$\\dot\\theta_0$",
    "t_max": "$t_{\\max}$",
    "dt": "$\\Delta t$",
    "threshold": "singularity threshold",
    "g": "$g$",
    "model": "model",
    "gamma": "$\\gamma$",
}

#: A unit as a page prints it, where the command line's help writes it otherwise (``m/s^2``, ``fraction of r0``);
#: a dimensionless parameter (``-``) shows none.
UNITS_SHOWN = {"m/s^2": "m/s\u00b2", "1/s": PER_SECOND, "-": "", "fraction of r0": "fraction of $r_0$"}

#: The headers of a page's parameter table (:func:`parameter_rows`): the last column is the name a re-run
#: of the page takes (``papermill ... -p mu 3``), which the methods appendix explains.
PARAMETER_HEADERS = ("quantity", "value", "unit", "meaning", "name for a re-run")


def parameter_rows(params: dict) -> list[tuple]:
    """Rows ``(symbol, value, unit, meaning, name)`` of the parameter table of a page
    (headers :data:`PARAMETER_HEADERS`; the symbol from :data:`SYMBOLS`).

    ``params`` maps the template's parameter names to values; names not in
    :data:`PARAMETER_DOC` raise ``ValueError``, missing ones are skipped.
    """
    doc = PARAMETER_DOC + MODEL_DOC
    known = {name for name, _, _ in doc}
    unknown = sorted(set(params) - known)
    if unknown:
        raise ValueError(f"unknown parameters {unknown}; allowed: {[n for n, _, _ in doc]}")
    return [
        (SYMBOLS.get(name, name), params[name], UNITS_SHOWN.get(unit, unit), meaning, f"`{name}`")
        for name, unit, meaning in doc
        if name in params
    ]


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
    values = dict(
        mu=mu, theta0=theta0, r0=r0, rdot0=rdot0, thetadot0=thetadot0, t_max=t_max, dt=dt, threshold=threshold, g=g
    )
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
