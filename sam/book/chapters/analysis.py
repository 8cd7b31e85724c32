"""The analysis chapter (``notebooks/analysis.ipynb``): every catalogue figure classified by measurement.

The notebook holds the narrative and calls these functions; the criteria's
constants come from :mod:`sam.analysis.classify` and the periodic-orbit checks from
:data:`PERIODIC_CHECKS`, so the page and the claims ledger judge
with the same numbers.
"""

from __future__ import annotations

import math

from sam.analysis import classify as C
from sam.analysis import vocabulary as V
from sam.analysis.diagnostics import LYAP_D0, LYAP_RENORM
from sam.analysis.paper import NICE
from sam.analysis.vocabulary import PERIOD_CAP, PRINTED_ROUNDING, motion_word
from sam.book.ledger.cases import no_exponent_reason, no_return_reason
from sam.book.ledger.rules import LedgerContext
from sam.book.pages.links import figure_titles, page_link
from sam.book.pages.report import fmt, length

__all__ = [
    "PERIODIC_CHECKS",
    "context",
    "criteria_values",
    "figures_table",
    "figures_values",
    "periodic_table",
    "periodic_values",
]

#: The analysis chapter's table of exactly periodic orbits near figures that
#: look periodic (catalogue id or (mu, theta0 in degrees)).
PERIODIC_CHECKS = (
    ("wiki-mu1.173", None),
    ("wiki-mu1.555", None),
    ("wiki-mu1.667", None),
    ("wiki-mu2.394", None),
    ("code-mu4.177", NICE),
)


def context(lyap_horizon: float = C.LYAP_HORIZON, outdir=None) -> LedgerContext:
    """Every catalogue figure simulated and classified (:meth:`LedgerContext.build`), the Lyapunov
    exponents over ``lyap_horizon`` s (the ledger's :data:`sam.analysis.classify.LYAP_HORIZON` by default);
    each figure's robustness study read from ``outdir`` (the robustness chapter's file) when it holds it."""
    ctx = LedgerContext.build(outdir=outdir)
    if lyap_horizon != C.LYAP_HORIZON:
        ctx.classes = {e.id: C.classify(ctx.trajs[e.id], lyap_horizon=lyap_horizon) for e in ctx.entries}
    return ctx


def criteria_values(ctx: LedgerContext, lyap_horizon: float) -> dict:
    """The numbers the criteria's list in the notebook pastes (glue keys without the ``analysis/`` prefix), formatted:
    the criteria's constants and the integrable orbit's finite-time exponent
    (:func:`sam.book.pages.report.markdown_values` typesets them)."""
    g3 = ctx.classes["gallery-mu3"]
    return {
        "unbounded": rf"$r_{{\max}} > {C.UNBOUNDED_FACTOR:g}\, r_0$",
        "growing_tail": f"{C.GROWING_TAIL:.0%}",
        "d0": f"{LYAP_D0:g}",
        "renorm": f"{LYAP_RENORM:g}",
        "horizon": f"{lyap_horizon:g}",
        "chaos_threshold": f"{C.CHAOS_THRESHOLD:g}",
        "chaos_ratio": rf"$\lambda(T) \ge {C.CHAOS_RATIO:g}\,\lambda(T/2)$",
        "lyap_min_time": f"{C.LYAP_MIN_TIME:g}",
        "g3_lyapunov": f"{g3.lyapunov:.3f}",
        "g3_lyapunov_t": f"{g3.lyapunov_t:g}",
        "periodic_tol": f"{C.PERIODIC_TOL:g}",
        "rounding": f"{PRINTED_ROUNDING:g}",
        "period_cap": f"{PERIOD_CAP:g}",
        "return_min_time": f"{C.RETURN_MIN_TIME:g}",
        "pivot_term": V.term("launched from the pivot"),
    }


def figures_table(ctx: LedgerContext) -> tuple:
    """``(headers, rows)``: one row per figure with its run, singular, bounded, exponent, return and motion."""
    from sam.book.chapters.robustness import orbit_text, program_text

    headers = [
        "figure",
        "$\\mu$",
        "$\\theta_0$ (°)",
        "the paper's program: run; $r_{\\min}/r_0$",
        "the orbit (verdict)",
        "bounded ($r_{\\max}$ / bound, m)",
        "the paper's program: $\\lambda$ (s⁻¹)",
        "closest return",
        "motion (the paper's program)",
    ]
    titles = figure_titles(ctx.entries)
    rows = []
    for e in ctx.entries:
        c = ctx.classes[e.id]
        d = ctx.studies[e.id]
        bound = "bounded" if c.bounded is True else ("unbounded" if c.bounded is False else "undetermined")
        # a missing value is said in words of why, never "n/a"
        limit = length(c.energy_bound) if math.isfinite(c.energy_bound) else "none: $\\mu \\le 1$"
        no_exponent, no_return = no_exponent_reason(c), no_return_reason(c)
        # a launch from next to the pivot has its own r0 and threshold (the criteria's 0.01 is the paper's)
        pivot = (
            f"launched from the pivot ($r_0$ = {e.r0:g} m, threshold {e.threshold:g} $r_0$); "
            if ctx.pivot.get(e.id)
            else ""
        )
        motion = motion_word(c.motion)
        rows.append(
            (
                page_link(e.id, titles),
                f"{e.mu:g}",
                f"{e.theta0:g}",
                f"{pivot}{program_text(d)}; {length(c.r_min / e.r0)}",
                orbit_text(d) if orbit_text(d) == d["verdict"] else f"{orbit_text(d)} ({d['verdict']})",
                f"{bound} ({length(c.r_max)} / {limit})",
                f"none: {no_exponent}"
                if no_exponent
                else f"{fmt(c.lyapunov, '.3g')} over {fmt(c.lyapunov_t, '.0f')} s",
                f"none: {no_return}" if no_return else fmt(c.return_distance, ".2g"),
                f"**{motion}**"
                + (
                    f" (it loses {100 * C.energy_loss(ctx.trajs[e.id]):.0f}% of its energy)"
                    if c.motion == "damped"
                    else ""
                ),
            )
        )
    return headers, rows


def figures_values(ctx: LedgerContext) -> dict:
    """The counts the notebook's sentence under the figures' table pastes (glue keys without the ``analysis/``
    prefix): how many figures are singular (by the paper's program and by the converged orbit), robust, bounded,
    and the list of motions with their counts (a phrase built from the classes)."""
    from sam.analysis import robustness as RB
    from sam.book.chapters.robustness import verdict_counts

    counts = {}
    for c in ctx.classes.values():
        m = motion_word(c.motion)
        counts[m] = counts.get(m, 0) + 1
    v = verdict_counts(ctx.studies)
    return {
        "n_figures": f"{len(ctx.entries)}",
        "n_singular": f"{sum(c.singular for c in ctx.classes.values())}",
        "n_singular_orbit": f"{sum(d['converged'] == RB.SINGULAR for d in ctx.studies.values())}",
        "n_robust": f"{v[RB.ROBUST]}",
        "n_artefact": f"{v[RB.ARTEFACT]}",
        "n_undecidable": f"{v[RB.UNDECIDABLE]}",
        "n_bounded": f"{sum(c.bounded is True for c in ctx.classes.values())}",
        "motions": ", ".join(f"{n} {k}" for k, n in sorted(counts.items())),
    }


def _periodic_label(key, spec, entries, link: bool = True) -> str:
    """How the analysis chapter names one of :data:`PERIODIC_CHECKS`: a catalogue figure by its title (a link to its
    page when ``link``), Program 1's comment by its case (never by the key, an id)."""
    if spec is None:
        return page_link(key, figure_titles(entries)) if link else figure_titles(entries)[key]
    return f"Program 1's comment, {V.case_label(*spec)}"


def periodic_table(ctx: LedgerContext) -> tuple:
    """``(headers, rows)``: for each of :data:`PERIODIC_CHECKS`, the nearest exactly periodic orbit."""
    headers = [
        "figure",
        "$\\mu$",
        "$\\theta_0$ (°)",
        "closest return (80 s)",
        "$\\mu^*$",
        "$\\mu^* - \\mu$",
        "symmetry",
        "period $T$ (s)",
        "turning points",
        "residual",
    ]
    rows = []
    for key, spec in PERIODIC_CHECKS:
        mu, th, d, t_ret, p = ctx.periodic_orbit(key, spec)
        label = _periodic_label(key, spec, ctx.entries)
        rows.append(
            (
                label,
                f"{mu:g}",
                f"{math.degrees(th):g}",
                f"{fmt(d, '.2g')} at {fmt(t_ret, '.2f')} s" if math.isfinite(d) else "none: the orbit does not return",
                fmt(p.mu, ".4f"),
                fmt(p.mu - mu, "+.2e"),
                f"{p.kind} {p.event_index}",  # as the periodic-orbits page writes it
                fmt(p.period, ".4f"),
                f"{p.turning_points}",
                fmt(p.return_residual, ".1e"),
            )
        )
    return headers, rows


def periodic_values(ctx: LedgerContext) -> dict:
    """What the notebook's sentence under the periodic orbits' table pastes (glue keys without the ``analysis/``
    prefix, beside the printed rounding of :func:`criteria_values`): which printed ``mu`` lie within the rounding of
    an exactly periodic orbit and how far the others are (two lists built from the root finding)."""
    found = [(key, ctx.periodic_orbit(key, spec)) for key, spec in PERIODIC_CHECKS]

    def near(mu, p):  # the book's "periodic" (vocabulary.TERMS): within the rounding, period at most PERIOD_CAP
        return p.found and abs(p.mu - mu) <= PRINTED_ROUNDING and p.period <= PERIOD_CAP

    specs = dict(PERIODIC_CHECKS)
    inside = [_periodic_label(k, specs[k], ctx.entries) for k, (mu, _, _, _, p) in found if near(mu, p)]
    outside = [(_periodic_label(k, specs[k], ctx.entries), mu, p) for k, (mu, _, _, _, p) in found if not near(mu, p)]
    return {
        "periodic_inside": "; ".join(inside) or "none",
        "periodic_outside": "; ".join(
            f"{k} (nearest $\\mu^*$ = {p.mu:.5f}, period {p.period:.3f} s, {abs(p.mu - mu):.4f} away)"
            for k, mu, p in outside
        )
        or "none",
    }
