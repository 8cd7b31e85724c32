"""The robustness chapter (``notebooks/robustness.ipynb``): every figure's two answers, computed once.

The study of each catalogue figure (:mod:`sam.analysis.robustness`, with the orbit's Lyapunov exponent
and its spread, :mod:`sam.analysis.exponents`) is computed once, by this chapter right after the runs page
(the study's rung at the paper's step is the figure's stored run, :mod:`sam.book.runstore`), and written to
:data:`STUDIES_FILE`; the analysis chapter, the ledger, every figure page and the
conclusions read it from there (:func:`studies_for`), so a figure has one answer to each of the two
questions, the paper's program and the orbit, wherever it is quoted. A file written by other code or for
other inputs is not used (the reader computes the study itself).
"""

from __future__ import annotations

import json
from pathlib import Path

from sam.analysis import exponents as X
from sam.analysis import robustness as R
from sam.book.pages.links import linker
from sam.book.pages.report import fmt, length, markdown_table, signed_percent

__all__ = [
    "STUDIES_FILE",
    "page_study",
    "compute_studies",
    "write_studies",
    "load_studies",
    "studies_for",
    "study_for_page",
    "outcome_words",
    "program_text",
    "orbit_text",
    "pivot_sentence",
    "follows_label",
    "follows_value",
    "card_text",
    "figure_rows",
    "ladder_entries",
    "ladder_alts",
    "figure_table",
    "summary_rows",
    "SUMMARY_HEADERS",
    "verdict_counts",
    "findings_values",
    "not_robust_markdown",
    "ladder_figures",
    "EXPONENT_HEADERS",
    "exponent_rows",
]


def page_study(mu, run: dict, model: str = "sam", extra=None, paper=None) -> dict:
    """The study a figure page computes and stores (``run``: :func:`sam.simulate` keywords): the robustness study
    (:func:`sam.analysis.robustness.study_dict`) with the orbit's Lyapunov exponent and its spread under
    ``"exponent"`` (:func:`sam.analysis.exponents.orbit_exponent`). ``model``, ``extra``: the model integrated
    (:func:`sam.analysis.robustness.robustness_study`); ``paper``: the figure's stored run, the study's rung at
    the paper's step (integrated when None); ``"pivot"`` is the SAM's launch test of the initial state."""
    from sam.analysis.vocabulary import launched_from_pivot

    study = R.robustness_study(mu, **run, model=model, extra=extra, paper=paper)
    return {
        **R.study_dict(study),
        "exponent": X.spread_dict(X.orbit_exponent(study)),
        "pivot": launched_from_pivot(mu, **run),
    }


def outcome_words(status: str, t_end: float, decimals: int = 3, t_max: float | None = None, last: bool = True) -> str:
    """``"singular at 1.353 s"`` / ``"non-singular (ran to 79.999 s)"`` for a run's status and end time; with the
    run's requested ``t_max``, a run that completed its grid says so: ``"non-singular (ran the full $t_{\\max}$ =
    80 s, its last step at 79.999 s)"`` (a grid of step ``dt`` ends one step before ``t_max``; ``last=False``: without
    the last step, as a ladder of runs says it)."""
    if R.outcome_class(status) == R.SINGULAR:
        how = "singular" if status == "singular" else "overflow"
        return f"{how} at {t_end:.{decimals}f} s"
    if t_max is not None and status == "completed":
        step = f", its last step at {t_end:.{decimals}f} s" if last else ""
        return f"non-singular (ran the full {T_MAX} = {fmt(t_max, 'g')} s{step})"
    return f"non-singular (ran to {t_end:.{decimals}f} s)"


#: How the figure page writes the requested end time of a run.
T_MAX = "$t_{\\max}$"


def _ms(dt: float) -> str:
    return f"{dt * 1e3:g} ms"


def program_text(d: dict) -> str:
    """The paper's program's answer: its outcome at its own step, in the one wording every page gives it (a
    completed run ran the full :math:`t_{\\max}`, :func:`outcome_words`; its last step is in the figure page's
    table of runs)."""
    paper = next(r for r in d["steps"] if r["dt"] == d["inputs"]["dt"])
    return outcome_words(paper["status"], paper["t_end"], t_max=d["inputs"]["t_max"], last=False)


def orbit_text(d: dict) -> str:
    """The orbit's answer: the converged class, with the exit time to its agreed digits, or "not decidable"; for an
    orbit launched from the pivot, that it is singular by construction, and what its run does."""
    if d["converged"] is None:
        run = R.UNDECIDABLE
    elif d["converged"] == R.SINGULAR:
        run = f"singular at {d['exit_text']}"
    else:
        run = "non-singular"
    if d.get("pivot"):
        return f"launched from the pivot, singular by construction; within its run: {run}"
    return run


def pivot_sentence(d: dict) -> str:
    """For an orbit launched from the pivot (``d["pivot"]``), in one sentence: singular by construction, and how
    its run ended ("Singular by construction (launched from the pivot); its run completed at t = 5.000 s.")."""
    paper = next(r for r in d["steps"] if r["dt"] == d["inputs"]["dt"])
    if R.outcome_class(paper["status"]) == R.SINGULAR:
        end = f"its run stopped at the threshold at t = {paper['t_end']:.3f} s"
    else:
        end = f"its run completed at t = {paper['t_end']:.3f} s"
    return f"Singular by construction (launched from the pivot); {end}."


def follows_label(d: dict) -> str:
    """The name of the time up to which the paper's curve can be trusted, the time the figure is drawn solid to
    (:func:`sam.book.chapters.trajectory.page_figure` with ``program_agreement``): every place that says it uses
    these words."""
    from sam.analysis.decidable import AGREEMENT_FRACTION  # the tolerance's one home (robustness_study)
    from sam.book.pages import numberformat as NF

    radius = "the threshold radius" if d["inputs"].get("threshold") else "the paper's threshold radius"
    return (
        f"the paper's curve follows the orbit (the figure's solid curve: its tolerance, the paper's RK4 within "
        f"{NF.mathjax(d['agreement_tol'], 1)} m of the orbit, is {fmt(100 * AGREEMENT_FRACTION, 'g')}% of "
        f"{radius}) "
        "up to"
    )


def follows_value(d: dict) -> str:
    """That time (``program_agreement``, to 2 decimals as the figure's legend), or "the end of the run"."""
    return "the end of the run" if d["program_agreement"] is None else f"{d['program_agreement']:.2f} s"


def card_text(d: dict) -> str:
    """A gallery card's line under the figure: the outcome (for an orbit launched from the pivot,
    :func:`pivot_sentence`) and the time the figure is drawn solid to, named as on the figure page."""
    head = pivot_sentence(d) if d.get("pivot") else f"The paper's program: {program_text(d)}."
    tail = follows_label(d)
    return f"{head} {tail[0].upper()}{tail[1:]} {follows_value(d)}."


def _step_decimals(dt: float) -> int:
    """Decimals that show a time on the grid of step ``dt`` (at least 3)."""
    return max(3, min(9, len(f"{dt:.9f}".rstrip("0").split(".")[1])))


def _against_threshold(margin, radius) -> str:
    """``r_min``'s place against the threshold radius, as a reader says it: a multiple of it when far,
    a percentage above (or below) it when near; ``margin`` is ``r_min / radius - 1`` (``None``: not known)."""
    if margin is None:
        return ""
    if margin >= 1:
        return f", {1 + margin:.3g} times the threshold radius {radius:g} m"
    side = "above" if margin >= 0 else "below"
    return f", {signed_percent(abs(margin)).lstrip('+')} {side} the threshold radius {radius:g} m"


def _ladder(runs, key, label, decimals, t_max=None) -> str:
    return "; ".join(
        f"{label(r[key])}: {outcome_words(r['status'], r['t_end'], decimals(r), t_max, last=False)}" for r in runs
    )


def figure_rows(d: dict) -> list:
    """Rows ``(quantity, value)`` of a figure page's robustness table (``d``:
    :func:`sam.analysis.robustness.study_dict`)."""
    dt = d["inputs"]["dt"]
    rtols = [r["rtol"] for r in d["accurate"]]
    paper = next(r for r in d["steps"] if r["dt"] == dt)
    thr = d["inputs"]["threshold"]
    t_max = d["inputs"]["t_max"]
    margin = paper["margin"]
    rows = [
        (f"answer of {R.PROGRAM} (its RK4 at dt = {_ms(dt)})", program_text(d)),
        (f"answer of {R.ORBIT} (DOP853 at rtol = atol = {', '.join(f'{x:g}' for x in rtols)})", orbit_text(d)),
        ("verdict on the outcome", f"**{d['verdict']}**"),
    ]
    if d["exit_verdict"] is not None:
        rows.append(("verdict on the exit time", d["exit_verdict"]))
    rows += [
        ("the paper's RK4 at other steps", _ladder(d["steps"], "dt", _ms, lambda r: _step_decimals(r["dt"]), t_max)),
        (
            "DOP853 at each tolerance",
            _ladder(
                d["accurate"],
                "rtol",
                lambda x: f"{x:g}",
                lambda r: 4 if r["status"] == "singular" else _step_decimals(dt),
                t_max,
            ),
        ),
        (
            "closest approach of the paper's run",
            f"smallest $r$: {length(paper['r_min'])} m" + _against_threshold(margin, thr * d["inputs"]["r0"]),
        ),
        (
            f"predictability horizon (the two most accurate runs part by more than {d['agreement_tol']:.1g} m)",
            "not reached: they agree to the end of the run" if d["horizon"] is None else f"{d['horizon']:.2f} s",
        ),
        (follows_label(d), follows_value(d)),
    ]
    x = d.get("exponent")
    if x is not None:
        rows.append((exponent_label(x), f"{x['text']}: {X.verdict_text(x)}"))
    return rows


def exponent_label(x: dict) -> str:
    """What an exponent was measured over: the RK4 estimate on the orbit before its threshold crossing, the time the
    baseline run reached, and the settings it was spread over."""
    reached = x.get("reached_span")
    over = f"its first {reached:.4g} s" if reached is not None else f"its first {x['span']:.4g} s"
    return (
        f"Lyapunov exponent, RK4 estimate over {over} (a run of its own, stopped earlier at the orbit's threshold "
        "crossing if it comes; spread over three "
        "steps, two separations and two renormalisation times)"
    )


def figure_table(d: dict) -> str:
    """The figure page's robustness table (Markdown)."""
    return markdown_table(["question", "answer"], figure_rows(d))


#: The chapter's file in the build's output folder: ``{"sources": package hash, "studies": {id: study}}``.
STUDIES_FILE = "robustness.json"


def _inputs(entry) -> dict:
    d = {"mu": float(entry.mu), **{k: float(v) for k, v in entry.simulate_kwargs().items()}}
    model = getattr(entry, "model", "sam")
    if model != "sam":  # as sam.analysis.robustness.study_dict records it
        d.update({"model": model, **dict(getattr(entry, "extra", ()))})
    return d


def compute_studies(entries, log=None, runs=None) -> dict:
    """``{figure_id: page_study}`` for ``entries`` (catalogue entries), in their order; ``runs``: ``{figure_id:
    trajectory}``, each figure's stored run (:func:`sam.book.runstore.runs_for`), its study's rung at the paper's
    step (integrated when None)."""
    out = {}
    for e in entries:
        model = getattr(e, "model", "sam")
        paper = {} if runs is None else {"paper": runs[e.id]}
        out[e.id] = (
            page_study(e.mu, e.simulate_kwargs(), **paper)
            if model == "sam"
            else page_study(e.mu, e.simulate_kwargs(), model, dict(getattr(e, "extra", ())), **paper)
        )
        if log:
            log(e.id)
    return out


def write_studies(studies: dict, outdir) -> Path:
    """Write ``studies`` to ``<outdir>/robustness.json`` (whole or not at all), stamped with the hash of the
    sources this module imports (:func:`sam.core.imports.module_hash`)."""
    from sam.core.atomicio import write_text
    from sam.core.imports import module_hash

    stamp = module_hash(__name__)

    path = Path(outdir) / STUDIES_FILE
    write_text(
        path, json.dumps({"sources": stamp, "studies": studies}, indent=1, sort_keys=True, allow_nan=False) + "\n"
    )
    return path


def load_studies(outdir, entries) -> dict:
    """``{figure_id: study}`` from ``<outdir>/robustness.json`` for the entries whose study it holds for their
    current inputs; ``{}`` when the file is absent, unreadable or written by other code."""
    from sam.core.imports import module_hash

    stamp = module_hash(__name__)

    try:
        data = json.loads((Path(outdir) / STUDIES_FILE).read_text(encoding="utf-8"))
        if data.get("sources") != stamp:
            return {}
        stored = data["studies"]
        return {
            e.id: stored[e.id]
            for e in entries
            if isinstance(stored.get(e.id), dict) and stored[e.id].get("inputs") == _inputs(e)
        }
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return {}


def studies_for(entries, outdir=None) -> dict:
    """``{figure_id: study}`` for ``entries``: read from the chapter's file when ``outdir`` holds it, the rest
    computed here."""
    have = load_studies(outdir, entries) if outdir is not None else {}
    missing = [e for e in entries if e.id not in have]
    have.update(compute_studies(missing))
    return {e.id: have[e.id] for e in entries}


def study_for_page(figure_id: str, mu, run: dict, outdir, model: str = "sam", extra=None) -> dict:
    """The study a figure page shows: the chapter's for ``figure_id`` when it was made for exactly this run
    (and model), else computed now (a page run by hand with other parameters)."""
    from types import SimpleNamespace

    extra = tuple((extra or {}).items())
    entry = SimpleNamespace(id=figure_id, mu=mu, simulate_kwargs=lambda: run, model=model, extra=extra)
    got = load_studies(outdir, [entry])
    if figure_id in got:
        return got[figure_id]
    return page_study(mu, run) if model == "sam" else page_study(mu, run, model, dict(extra))


SUMMARY_HEADERS = (
    "figure",
    f"{R.PROGRAM} (its RK4 at the figure's step)",
    f"{R.ORBIT} (converged DOP853)",
    "verdict",
    "predictability horizon",
)


def summary_rows(entries, studies: dict, link=None) -> list:
    """One row per figure: the two answers, the verdict, the horizon (:data:`SUMMARY_HEADERS`); the figure linked
    by its title (``link``, by default :func:`sam.book.pages.links.linker`)."""
    link = link or linker(entries)
    rows = []
    for e in entries:
        d = studies[e.id]
        rows.append(
            (
                link(e.id),
                program_text(d),
                orbit_text(d),
                d["verdict"],
                "not reached" if d["horizon"] is None else f"{fmt(d['horizon'], '.2f')} s",
            )
        )
    return rows


def verdict_counts(studies: dict) -> dict:
    """``{verdict: number of figures}`` in :data:`sam.analysis.robustness.VERDICTS` order."""
    return {v: sum(d["verdict"] == v for d in studies.values()) for v in R.VERDICTS}


def method_values() -> dict:
    """The method's constants as the page's prose states them (glue keys without the ``robustness/`` prefix), read
    from their homes, never typed: the step ladder's factors (:data:`sam.analysis.robustness.STEP_FACTORS`, and the
    rungs added when its finest two disagree, ``EXTRA_FACTORS``), the accurate integrator's tolerances
    (:data:`sam.analysis.robustness.RTOLS`) and the measure of "the same orbit" (a fraction of the threshold radius,
    :data:`sam.analysis.decidable.AGREEMENT_FRACTION`, in mm for the paper's figures: threshold 0.01 of r0 = 1 m).

    >>> v = method_values(); v["ladder"], v["n_rtols"]
    ('2, 0.5, 0.25 and 0.1', 'four')
    """
    from sam.analysis import decidable as D
    from sam.book.catalogue import count_words
    from sam.book.pages import numberformat as NF
    from sam.core.runspec import R0, THRESHOLD

    def listed(xs):
        xs = [f"{x:g}" for x in xs]
        return xs[0] if len(xs) == 1 else ", ".join(xs[:-1]) + " and " + xs[-1]

    rtols = sorted(R.RTOLS, reverse=True)
    return {
        "ladder": listed(f for f in R.STEP_FACTORS if f != 1.0),
        "extra_rungs": listed(R.EXTRA_FACTORS),
        "n_rtols": count_words(len(R.RTOLS)),
        "rtols": f"{NF.mathjax(rtols[0], 1)} to {NF.mathjax(rtols[-1], 1)}",
        "agreement_percent": signed_percent(D.AGREEMENT_FRACTION, 0).lstrip("+"),
        "agreement_mm": f"{D.AGREEMENT_FRACTION * THRESHOLD * R0 * 1e3:g} mm",
        # why positions, not r and theta apart: the arc a third of a radian spans at the threshold radius
        "threshold_radius": f"{THRESHOLD * R0:g} m",
        "third_radian_mm": f"{THRESHOLD * R0 / 3 * 1e3:.1f} mm",
    }


def findings_values(entries, studies) -> dict:
    """The counts the notebook's paragraph of findings pastes (glue keys without the ``robustness/`` prefix): the
    figures, their verdicts, and the runs the paper's program stops at the threshold with how many of their exit
    times are the orbit's."""
    counts = verdict_counts(studies)
    exits = [studies[e.id] for e in entries if studies[e.id]["exit_verdict"] is not None]
    return {
        "n_figures": f"{len(entries)}",
        "n_robust": f"{counts[R.ROBUST]}",
        "n_artefact": f"{counts[R.ARTEFACT]}",
        "n_undecidable": f"{counts[R.UNDECIDABLE]}",
        "n_exits": f"{len(exits)}",
        "n_exits_robust": f"{sum(d['exit_verdict'] == R.ROBUST for d in exits)}",
    }


def not_robust_markdown(entries, studies) -> list:
    """The chapter's findings after their counts: one line per figure whose outcome is not robust, as one Markdown
    list (built from the studies); ``[]`` when every outcome is robust."""
    link = linker(entries)
    lines = []
    for e in entries:
        d = studies[e.id]
        if d["verdict"] == R.ROBUST:
            continue
        steps = "; ".join(
            f"{_ms(r['dt'])}: {outcome_words(r['status'], r['t_end'], _step_decimals(r['dt']))}" for r in d["steps"]
        )
        lines.append(
            f"- {link(e.id)} (**{d['verdict']}**): the paper's program: {program_text(d)}; the "
            f"orbit: {orbit_text(d)}. The paper's RK4 at other steps: {steps}."
        )
    return ["\n".join(lines)] if lines else []


def ladder_entries(entries, studies) -> list:
    """The catalogue figures that have a ladder figure (:func:`ladder_figures`): those that some run ends at the
    threshold, in catalogue order."""
    return [
        e
        for e in entries
        if not all(r["status"] == "completed" for r in studies[e.id]["steps"] + studies[e.id]["accurate"])
    ]


def ladder_alts(entries, studies) -> list:
    """The words for the alt text of each ladder figure (:func:`ladder_figures`, same order): which figure (its
    title: :math:`\\mu`, :math:`\\theta_0`), the paper's program's outcome, the orbit's and the verdict, from its
    study."""
    return [
        f"The end of each run of the figure {e.title} against the RK4 step, from the paper's step down: the paper's "
        f"program: {program_text(studies[e.id])}; the orbit: {orbit_text(studies[e.id])}; verdict: "
        f"{studies[e.id]['verdict']}."
        for e in ladder_entries(entries, studies)
    ]


def ladder_figures(entries, studies) -> list:
    """One figure per catalogue figure that some run ends at the threshold: exit time against the RK4 step, the
    converged orbit's answer as a line (or each tolerance's end where it is not decidable)."""
    import matplotlib.pyplot as plt

    figs = []
    for e in ladder_entries(entries, studies):
        d = studies[e.id]
        fig, ax = plt.subplots(figsize=(5.2, 3.4), dpi=100, layout="constrained")
        dts = [r["dt"] * 1e3 for r in d["steps"]]
        ts = [r["t_end"] for r in d["steps"]]
        sing = [r["status"] != "completed" for r in d["steps"]]
        ax.plot(dts, ts, color="0.6", lw=0.8, zorder=1)
        ax.scatter(
            [x for x, s in zip(dts, sing, strict=True) if s],
            [t for t, s in zip(ts, sing, strict=True) if s],
            color="C3",
            zorder=2,
            label="the paper's RK4: reached the threshold",
        )
        ax.scatter(
            [x for x, s in zip(dts, sing, strict=True) if not s],
            [t for t, s in zip(ts, sing, strict=True) if not s],
            color="C0",
            marker="s",
            zorder=2,
            label="the paper's RK4: ran the whole time",
        )
        paper_dt = d["inputs"]["dt"] * 1e3
        ax.axvline(paper_dt, color="0.3", ls=":", lw=1)
        ax.annotate(
            " the paper's step",
            (paper_dt, 0.02),
            xycoords=("data", "axes fraction"),
            ha="left",
            va="bottom",
            fontsize=8,
            color="0.3",
        )
        ax.set_ylim(0, d["inputs"]["t_max"] * 1.08)
        if d["converged"] == R.SINGULAR:
            ax.axhline(d["exit_time"], color="k", lw=1, label=f"the orbit: singular at {d['exit_text']}")
        elif d["converged"] == R.NONSINGULAR:
            ax.axhline(d["inputs"]["t_max"], color="k", lw=1, label="the orbit: non-singular")
        else:
            for a in d["accurate"]:
                ax.axhline(a["t_end"], color="k", lw=0.6, ls="--")
            ax.plot([], [], color="k", lw=0.6, ls="--", label="DOP853 at each tolerance (they disagree)")
        ax.set_xscale("log")
        ax.set_xticks(dts, [f"{x:g}" for x in dts])
        ax.minorticks_off()
        ax.set_xlabel("RK4 step (ms)")
        ax.set_ylabel("end of the run (s)")
        ax.set_title(f"{e.id}: {d['verdict']}", fontsize=10)
        ax.legend(fontsize=7, loc="best")
        figs.append(fig)
    return figs


EXPONENT_HEADERS = ("figure", "part of the orbit used (s)", "exponent \u00b1 spread", "verdict")


def exponent_rows(entries, studies, link=None) -> list:
    """One row per figure: the orbit's Lyapunov exponent before its threshold crossing, with its spread over the
    method's settings (:mod:`sam.analysis.exponents`)."""
    link = link or linker(entries)
    rows = []
    for e in entries:
        x = studies[e.id]["exponent"]
        reached = x.get("reached_span")
        rows.append((link(e.id), f"{reached:.4g}" if reached is not None else "n/a", x["text"], X.verdict_text(x)))
    return rows
