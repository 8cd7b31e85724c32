"""The conclusions chapter (``notebooks/conclusions.ipynb``): what this build found, from the files it wrote.

The notebook holds the narrative and calls these functions. :func:`load`
reads the figure pages' reports (``<id>.json``, :func:`sam.book.report.load_reports`)
and the claims ledger (``ledger.json``, absent from a build without the
ledger); the claims are put in words by :mod:`sam.book.ledgerpage`, the same
words as the ledger page's, and the predictability scans are the Lyapunov
chapter's ``decidable.json`` (:mod:`sam.analysis.decidable`). Each function
returns the Markdown of one paragraph or table; :func:`show_figures` and
:func:`show_decidable` display a whole section and glue its counts under
``conclusions/<name>``.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import NamedTuple

from sam.analysis import decidable as D
from sam.book import ledgerpage as P
from sam.book.ledger import LEDGER_FILE
from sam.book.catalogue import load_catalogue, load_groups
from sam.book.report import group_summary, load_reports, markdown_table, outcome_rows, say

__all__ = ["LEDGER_FILE", "NO_LEDGER", "STALE_SCANS", "Inputs", "load", "read_ledger", "in_short",
           "wikipedia_sections", "published_and_own", "figures_table", "figure_counts", "integrator_sentence",
           "parting_sentence", "show_figures", "decidable_scans", "decidable_markdown", "show_decidable"]

#: What the page says instead of the verdicts when the build has no ledger.
NO_LEDGER = ("The claims ledger is not part of this build (no `ledger.json` was written), so no verdicts are "
             "summarised here.")
#: The note printed when the Lyapunov chapter's scans could not be used and were computed on the page.
STALE_SCANS = "(The Lyapunov chapter's `decidable.json` was missing or stale; the scans were computed on this page.)"
#: The columns of the per-group table (:func:`figures_table`), one per value of :func:`sam.book.report.group_summary`.
_GROUP_COLUMNS = ["group", "figures", "completed", "singular", "overflow", "same outcome with DOP853",
                  "agree throughout", "within energy bound"]


class Inputs(NamedTuple):
    """What the page reads: the catalogue, its groups, one outcome row per figure, the ledger (or ``None``)."""

    entries: list
    groups: dict
    rows: list
    ledger: dict | None


def read_ledger(outdir) -> dict | None:
    """The claims ledger ``<outdir>/ledger.json``, or ``None`` when the build wrote none.

    Raises
    ------
    ValueError
        If the file is not a ledger (a JSON object with a ``"claims"`` list and a ``"sources"`` object).
    """
    path = Path(outdir) / LEDGER_FILE
    if not path.exists():
        return None
    return _ledger(json.loads(path.read_text(encoding="utf-8")), str(path))


def _ledger(ledger, what="ledger") -> dict:
    """``ledger`` if it has the form :func:`sam.book.ledger.write_ledger` writes, else ``ValueError``."""
    if not (isinstance(ledger, dict) and isinstance(ledger.get("claims"), list)
            and isinstance(ledger.get("sources"), dict)):
        raise ValueError(f"{what} must be a claims ledger: a dict with a 'claims' list and a 'sources' dict "
                         f"(got {type(ledger).__name__})")
    return ledger


def load(outdir, catalogue=None) -> Inputs:
    """The catalogue ``catalogue`` (the default one when ``None``), its groups, the outcome rows of its figures
    (:func:`sam.book.report.outcome_rows` of the reports in ``outdir``) and the ledger (:func:`read_ledger`).

    Raises ``FileNotFoundError`` naming the first figure report missing from ``outdir``.
    """
    entries = load_catalogue(catalogue)
    groups = load_groups(catalogue)
    rows = outcome_rows(entries, load_reports(outdir, entries))
    return Inputs(entries, groups, rows, read_ledger(outdir))


def in_short(ledger) -> list:
    """The paragraphs of "In short": the verdict counts and one sentence per source, or :data:`NO_LEDGER`."""
    if ledger is None:
        return [NO_LEDGER]
    ledger = _ledger(ledger)
    return [P.verdict_counts_table(ledger), P.by_source_summary(ledger)]


def wikipedia_sections(ledger) -> list:
    """The Wikipedia article's claims: confirmed, contradicted, not decidable, each under its bold title."""
    right, wrong, undecided = P.right_and_wrong(_ledger(ledger), "wikipedia")
    return ["**Confirmed by computation**\n\n" + right, "**Contradicted by computation**\n\n" + wrong,
            "**Not decidable by computation**\n\n" + undecided]


def published_and_own(ledger, sources=("pujol2010", "project")) -> list:
    """One paragraph per source of ``sources``: its claims' lists (:func:`sam.book.ledgerpage.right_and_wrong`),
    the empty ones left out."""
    ledger = _ledger(ledger)
    return ["\n".join(x for x in P.right_and_wrong(ledger, src) if x != "- none") for src in sources]


def figures_table(rows, groups) -> str:
    """The per-group outcome counts (:func:`sam.book.report.group_summary`) as a Markdown table."""
    return markdown_table(_GROUP_COLUMNS, group_summary(rows, groups))


def figure_counts(rows) -> dict:
    """``{"n_figures", "n_differ"}``: the figures, and those whose outcome differs under DOP853."""
    return {"n_figures": len(rows), "n_differ": sum(not r["same_outcome"] for r in rows)}


def integrator_sentence(rows) -> str:
    """Which figures end differently under the two integrators (with both outcomes), or that none does."""
    differ = [r for r in rows if not r["same_outcome"]]
    if not differ:
        return f"All {len(rows)} figures end the same way under both integrators."
    return ("The outcome depends on the integrator for "
            + ", ".join(f"[{r['id']}]({r['id']}.ipynb) (RK4 `{r['status']}` at {r['t_end']:.2f} s, DOP853 "
                        f"`{r['ref_status']}` at {r['ref_t_end']:.2f} s)" for r in differ)
            + ": for these the paper's figure shows what its algorithm computes, not a property of the "
              "exact motion. Neither integrator's outcome is the exact answer when it is decided after the orbit's "
              "predictability horizon (see below).")


def parting_sentence(rows) -> str | None:
    """The figures whose two integrations part, by increasing agreement fraction; ``None`` when all agree."""
    short = sorted((r for r in rows if not r["agrees_throughout"]), key=lambda r: r["agreement_fraction"])
    if not short:
        return None
    return ("Where the two integrations part (agreement time as a fraction of the time both reached): "
            + ", ".join(f"{r['id']} {r['agreement_fraction']:.0%}" for r in short) + ".")


def _glue(name: str, value) -> None:
    """Glue ``value`` under ``conclusions/<name>``, not displayed (read by other pages)."""
    from myst_nb import glue

    glue(f"conclusions/{name}", value, display=False)


def show_figures(rows, groups) -> None:
    """In the notebook: the section "The figures": the table, the counts glued, the two sentences."""
    say(figures_table(rows, groups))
    for name, value in figure_counts(rows).items():
        _glue(name, value)
    say(integrator_sentence(rows))
    parting = parting_sentence(rows)
    if parting:
        say(parting)


def decidable_scans(outdir, entries) -> tuple:
    """``(scans, computed_here)``: the Lyapunov chapter's scans of ``entries`` (``<outdir>/decidable.json``,
    :func:`sam.analysis.decidable.read_scans`), or, when that file is missing or stale, the scans computed now
    (``computed_here`` True)."""
    scans = D.read_scans(Path(outdir) / D.SCANS_FILE, entries)
    if scans is not None:
        return scans, False
    return D.scan_dicts(D.figure_scans(entries)), True


def decidable_markdown(scans, rows) -> list:
    """The scans' table beside the paper's RK4 outcomes (``rows``) and one bullet per scan's statement; an
    empty list when there are no scans."""
    headers, table, statements = D.scans_table(scans, {r["id"]: r for r in rows})
    if not table:
        return []
    return [markdown_table(headers, table), "\n".join(f"- {s}" for s in statements)]


def show_decidable(outdir, entries, rows) -> None:
    """In the notebook: the section on outcomes decided after the predictability horizon, its count of
    undecidable outcomes glued as ``conclusions/n_undecidable``."""
    scans, computed_here = decidable_scans(outdir, entries)
    if computed_here:
        say(STALE_SCANS)
    for text in decidable_markdown(scans, rows):
        say(text)
    _glue("n_undecidable", sum(not s["decidable"] for s in scans))
