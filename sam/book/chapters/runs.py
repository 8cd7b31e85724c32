"""The runs page (``notebooks/runs.ipynb``): every catalogue figure's run, integrated once and stored.

In the first wave of the build this page integrates each entry of the catalogue with the paper's RK4, with the
entry's own model and parameters, and stores it (:func:`sam.book.runstore.write_runs`); every other page that shows
or checks a figure's run reads it from there (:mod:`sam.book.runstore`). The page lists what was stored: one row
per figure (:func:`run_rows`).
"""

from __future__ import annotations

import math
from pathlib import Path

from sam.book import runstore
from sam.book.pages.links import linker
from sam.book.pages.report import fmt

__all__ = ["HEADERS", "compute", "run_rows", "summary_values"]

#: The columns of :func:`run_rows`.
HEADERS = ("figure", "model", "μ", "θ₀ (°)", "RK4 steps", "outcome", "end time (s)", "content hash")

_MODEL_WORDS = {"sam": "the paper's SAM", "damped": "SAM with a damped string"}


def compute(entries, outdir) -> dict:
    """Integrate and store the run of every entry in ``outdir``; ``{figure_id: trajectory}`` read back from the
    store (what the other pages will read)."""
    runstore.write_runs(entries, outdir)
    return runstore.runs_for(entries, Path(outdir))


def run_rows(entries, runs: dict, outdir, link=None) -> list:
    """One row per figure (:data:`HEADERS`): the figure, its model, mu, theta0 in degrees, the RK4 steps taken, the
    outcome, the end time and the first 12 hexadecimal digits of the stored file's sha256."""
    link = link or linker(entries)
    rows = []
    for e in entries:
        t = runs[e.id]
        model = getattr(e, "model", "sam")
        digest = runstore.content_hash(Path(outdir) / runstore.run_file(e.id))
        rows.append(
            (
                link(e.id),
                _MODEL_WORDS.get(model, model),
                fmt(e.mu, "g"),
                fmt(e.theta0, "g"),
                f"{len(t) - 1:,}",
                t.status,
                fmt(t.t_end, ".3f"),
                f"`{digest[:12]}`",
            )
        )
    return rows


def summary_values(entries, runs: dict) -> dict:
    """The page's numbers, formatted (the notebook's Markdown pastes them): how many runs, how many RK4 steps in
    all and in the longest, how many reached the paper's threshold near the pulley, the simulated time."""
    steps = sum(len(runs[e.id]) - 1 for e in entries)
    longest = max(entries, key=lambda e: len(runs[e.id]))
    return {
        "n": f"{len(entries)}",
        "steps": f"{steps:,}",
        "longest_steps": f"{len(runs[longest.id]) - 1:,}",
        "longest_t": fmt(runs[longest.id].t_end, ".3f"),
        "longest_id": f"`{longest.id}`",
        "singular": f"{sum(runs[e.id].status == 'singular' for e in entries)}",
        "t_end_max": fmt(max(runs[e.id].t_end for e in entries), ".3f"),
        "t_total": fmt(math.fsum(runs[e.id].t_end for e in entries), ",.1f"),
    }
