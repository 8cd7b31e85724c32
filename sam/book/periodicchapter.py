"""The periodic-orbits chapter's book side: the scanned brake orbits against the printed figures.

:func:`sam.analysis.periodic.scan_brake_orbits` finds the orbits; this module matches
them with the catalogue's figures that the paper or Wikipedia print
(:data:`PRINTED_GROUPS`), within the rounding of the printed ``mu``
(:data:`PRINTED_ROUNDING`), and writes the chapter's summary
(:data:`SCAN_FILE`) that the claims ledger reads.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from sam.book.catalogue import load_catalogue
from sam.analysis.periodic import BrakeOrbit, BrakeOrbitScan

__all__ = ["PRINTED_GROUPS", "PRINTED_ROUNDING", "printed_figures", "PrintedMatch", "match_printed",
           "nearest_orbits", "SCAN_FILE", "scan_summary", "write_scan_summary"]


#: Catalogue groups whose figures the paper or Wikipedia print (book/figures.yml).
PRINTED_GROUPS = ("wikipedia-comparison", "paper-own", "wikipedia-gallery")
#: Half a unit of the third decimal: the paper's captions print mu with three.
PRINTED_ROUNDING = 5e-4


def printed_figures(scan: BrakeOrbitScan, catalogue=None) -> tuple:
    """The catalogue figures (:data:`PRINTED_GROUPS`) with the scan's launch: from rest at ``+-theta0``.

    ``theta0`` and ``-theta0`` give the same ``r(t)`` and mirrored angles (the
    equations are symmetric under ``theta -> -theta``), so one scan covers
    both. Only entries with the scan's ``r0`` and ``g`` and ``mu`` in its range
    are returned, as ``FigureEntry`` objects (see :mod:`sam.book.catalogue`).
    """
    entries = load_catalogue() if catalogue is None else catalogue
    out = []
    for e in entries:
        if (e.group in PRINTED_GROUPS and e.rdot0 == 0.0 and e.thetadot0 == 0.0 and e.r0 == scan.r0 and e.g == scan.g
                and math.isclose(abs(math.radians(e.theta0)), abs(scan.theta0), rel_tol=0, abs_tol=1e-12)
                and scan.mu_min < e.mu <= scan.mu_max):
            out.append(e)
    return tuple(out)


@dataclass(frozen=True)
class PrintedMatch:
    """A scanned orbit and the printed figure nearest to it in ``mu``.

    Attributes
    ----------
    orbit : BrakeOrbit
    figure_id, group : str
        The nearest printed figure (catalogue id and group).
    figure_mu : float
        Its printed ``mu``.
    distance : float
        ``|mu* - figure_mu|``.
    shown : bool
        ``distance <= PRINTED_ROUNDING``: the printed ``mu`` is the orbit's ``mu*`` within rounding.
    """

    orbit: BrakeOrbit
    figure_id: str
    group: str
    figure_mu: float
    distance: float
    shown: bool


def match_printed(scan: BrakeOrbitScan, figures=None) -> tuple:
    """For every orbit of ``scan``, the nearest printed figure (:func:`printed_figures`).

    Returns a tuple of :class:`PrintedMatch`, one per orbit, in the scan's order.
    Ties (two figures at the same distance) go to the first in catalogue order.
    """
    figs = printed_figures(scan) if figures is None else tuple(figures)
    if not figs:
        raise ValueError("figures must not be empty (no printed figure with the scan's launch and range)")
    out = []
    for b in scan.orbits:
        e = min(figs, key=lambda f: abs(b.mu - f.mu))
        d = abs(b.mu - e.mu)
        out.append(PrintedMatch(b, e.id, e.group, float(e.mu), float(d), bool(d <= PRINTED_ROUNDING)))
    return tuple(out)


def nearest_orbits(scan: BrakeOrbitScan, figures=None) -> tuple:
    """For every printed figure (:func:`printed_figures`), the scanned orbit nearest in ``mu``.

    Returns a tuple of ``(FigureEntry, BrakeOrbit or None, distance)`` in
    catalogue order (``None`` and ``inf`` when the scan found no orbit).
    """
    figs = printed_figures(scan) if figures is None else tuple(figures)
    out = []
    for e in figs:
        b = min(scan.orbits, key=lambda o: abs(o.mu - e.mu), default=None)
        out.append((e, b, abs(b.mu - e.mu) if b is not None else math.inf))
    return tuple(out)


#: File the chapter ``periodic_orbits`` writes next to its executed notebook.
SCAN_FILE = "periodic_orbits.json"


def scan_summary(scan: BrakeOrbitScan, figures=None) -> dict:
    """A JSON-ready summary of ``scan``: its grid and bookkeeping, one row per
    orbit (with the nearest printed figure, :func:`match_printed`) and one row
    per printed figure (:func:`nearest_orbits`)."""
    head = {k: getattr(scan, k) for k in (
        "mu_min", "mu_max", "mu_step", "n_grid", "theta0", "r0", "g", "max_period", "dt", "threshold",
        "period_tol", "t_search", "n_brackets", "n_jumps", "n_roots", "n_seen_coarse")}
    rows = []
    for m in match_printed(scan, figures):
        b, p = m.orbit, m.orbit.orbit
        rows.append({
            "mu": p.mu, "period": p.period, "kind": p.kind, "event_index": p.event_index,
            "event_period": p.event_period, "period_divisor": p.period_divisor,
            "turning_points": p.turning_points, "return_residual": p.return_residual,
            "event_residual": p.event_residual, "turns": b.turns, "theta_span": b.theta_span,
            "encircles": b.encircles, "r_min": b.r_min, "r_max": b.r_max, "mu_fine": b.mu_fine,
            "resolved": b.resolved, "nearest_figure": m.figure_id, "nearest_group": m.group,
            "nearest_mu": m.figure_mu, "distance": m.distance, "shown": m.shown,
        })
    printed = [{"figure": e.id, "group": e.group, "mu": e.mu, "theta0_deg": e.theta0,
                "mu_star": b.mu if b is not None else math.nan, "period": b.period if b is not None else math.nan,
                "distance": d, "within_rounding": bool(d <= PRINTED_ROUNDING)}
               for e, b, d in nearest_orbits(scan, figures)]
    return {**head, "n_orbits": len(scan.orbits), "n_resolved": sum(b.resolved for b in scan.orbits),
            "printed_rounding": PRINTED_ROUNDING, "orbits": rows, "printed": printed}


def write_scan_summary(scan: BrakeOrbitScan, path, figures=None) -> Path:
    """Write :func:`scan_summary` as JSON to ``path``, whole or not at all (:mod:`sam.core.atomicio`)."""
    import json

    from sam.core.atomicio import write_text

    return write_text(path, json.dumps(scan_summary(scan, figures), indent=1, sort_keys=True, allow_nan=True) + "\n")
