"""The paper's code, run (``notebooks/paper_code.ipynb``): the published Program 1 against ``sam.simulate``.

The notebook holds the narrative and calls these functions; the runs
themselves are :mod:`sam.analysis.paper`'s (:func:`~sam.analysis.paper.check_figures`,
:func:`~sam.analysis.paper.reader_today`). Each function here returns the
``(headers, rows)`` of one table of the page (shown with
:func:`sam.book.pages.report.show_table`) or one paragraph of Markdown, and
:func:`write_report` writes :data:`REPORT_FILE`, the page's results as data
(nothing else in the build reads it).
"""

from __future__ import annotations

import math
from pathlib import Path

from sam.analysis import paper
from sam.analysis.vocabulary import case_label
from sam.book import runstore
from sam.book.catalogue import get_entry, load_catalogue, paper_figures
from sam.book.pages.links import page_link

__all__ = [
    "REPORT_FILE",
    "file_table",
    "parameters_sentence",
    "listing_markdown",
    "patches_table",
    "diff_example",
    "paper_entries",
    "check_figures",
    "checks_table",
    "checks_values",
    "messages_table",
    "findings_table",
    "pivot_message",
    "write_report",
    "closing_values",
]

#: The file the page writes into the build's output directory (:func:`write_report`).
REPORT_FILE = "paper_code.json"


def _yes(flag) -> str:
    """``"yes"``, or a bold ``"**no**"`` (the tables' yes/no cells)."""
    return "yes" if flag else "**no**"


def file_table(text: str) -> tuple:
    """The published file: where it comes from and the copy read here.

    Parameters
    ----------
    text : str
        The listing, :func:`sam.analysis.paper.listing_text` (counted for its lines).

    Returns
    -------
    headers, rows : list, list of tuple
        ``["item", "value"]`` and one row per item (repository, file, commit, the two blob ids, the
        copy's path, lines).
    """
    return ["item", "value"], [
        ("repository", paper.LISTING_REPOSITORY),
        (
            "file",
            f"[the repository's program file]({paper.LISTING_REPOSITORY.rstrip('/')}/blob/{paper.LISTING_COMMIT}/"
            f"{paper.LISTING_PATH.name})",
        ),
        ("commit that last changed it", f"`{paper.LISTING_COMMIT}`"),
        ("git blob id, published", f"`{paper.LISTING_BLOB}`"),
        ("git blob id of the copy read here", f"`{paper.git_blob_id(paper.LISTING_PATH.read_bytes())}`"),
        ("copy in this book's repository", "kept byte for byte beside the book's tests, with a note of its source"),
        ("lines", len(text.splitlines())),
    ]


def parameters_sentence(text: str) -> str:
    """The listing's own parameter lines (those a run replaces), in the order of
    :func:`sam.analysis.paper.listing_defaults` of ``text``."""
    defaults = paper.listing_defaults(text)
    return (
        "Its own parameters (the lines the runs below replace): "
        + ", ".join(f"`{paper.LISTING_PARAMETER_LINES[k][1]}`" for k in defaults)
        + "."
    )


def listing_markdown(text: str) -> str:
    """``text`` as a fenced Python code block."""
    return "```python\n" + text + "```"


def patches_table() -> tuple:
    """``(headers, rows)``: each of :data:`sam.analysis.paper.LISTING_PATCHES`, then the parameter lines and the
    saving epilogue that every run adds."""
    rows = [
        (
            f"`{p.name}`",
            f"`{p.old.strip()}`",
            f"`{p.new.strip().splitlines()[-1] if p.name != 'numpy2-math' else 'from numpy import * / import math'}`",
            p.reason,
        )
        for p in paper.LISTING_PATCHES
    ]
    rows.append(("parameters", "the nine lines above", "`name = <repr of the value>`", "the run's parameters"))
    rows.append(
        (
            "save",
            "(after the last line)",
            "`savez(file, variables=variables, flag=flag)`",
            "the arrays, read back from the file (numpy's `savez`, from the file's own `from numpy import *`)",
        )
    )
    return ["patch", "published", "replaced by", "why"], rows


def diff_example(figure_id: str) -> tuple:
    """``(values, diff)``: the whole difference between the published file and the text executed for one catalogue
    figure as a fenced block, and what the notebook's sentence introducing it pastes (glue keys without the
    ``paper_code/`` prefix): the figure, its parameters as its caption prints them and its ``t_max``."""
    example = paper.listing_parameters(get_entry(figure_id))
    values = {
        "diff_figure": f"`{figure_id}`",
        "diff_case": case_label(example.mu, math.degrees(example.theta0)),
        "diff_t_max": f"{example.max_time:g}",
    }
    return values, "```diff\n" + paper.listing_diff(example) + "```"


def paper_entries(catalogue=None) -> list:
    """The catalogue's figures with a role of :data:`sam.book.catalogue.PAPER_ROLES` (the paper's own figures),
    in catalogue order, from ``catalogue`` (the default catalogue when ``None``)."""
    return paper_figures(load_catalogue(catalogue))


def _checks(checks) -> tuple:
    """``checks`` as a tuple of :class:`sam.analysis.paper.FigureCheck`, or ``ValueError``."""
    checks = tuple(checks)
    if not checks or not all(isinstance(c, paper.FigureCheck) for c in checks):
        raise ValueError(f"checks must be one or more sam.analysis.paper.FigureCheck (got {checks!r})")
    return checks


def checks_table(checks) -> tuple:
    """``(headers, rows)``: one row per :class:`sam.analysis.paper.FigureCheck`, the listing against
    ``sam.simulate``."""
    headers = [
        "figure",
        "grid points computed",
        "outcome",
        "stop index equal",
        "max abs difference",
        "bit-identical",
        "listing run time (s)",
    ]
    titles = {c.figure_id: c.title for c in _checks(checks)}
    return headers, [
        (
            page_link(c.figure_id, titles),
            f"{c.points:,}",
            c.status,
            _yes(c.stop_equal),
            repr(c.max_abs_diff),
            _yes(c.bit_identical),
            f"{c.listing_seconds:.2f}",
        )
        for c in _checks(checks)
    ]


def checks_values(checks) -> dict:
    """What the notebook's sentence after the checks pastes (glue keys without the ``paper_code/`` prefix): how
    many figures are bit-identical, the verdict (:func:`sam.analysis.paper.reproduces_program1`, ``yes`` or
    ``no``), and the listing's steps, wall-clock time and time per step.

    Raises
    ------
    ValueError
        If ``checks`` is empty, is not made of ``FigureCheck``, or has no RK4 step at all.
    """
    checks = _checks(checks)
    n_ok = sum(c.bit_identical for c in checks)
    steps = sum(c.points - 1 for c in checks)
    if steps <= 0:
        raise ValueError(f"the checks computed no RK4 step (points: {[c.points for c in checks]})")
    secs = sum(c.listing_seconds for c in checks)
    verdict = paper.reproduces_program1(checks)
    return {
        "n_ok": f"{n_ok}",
        "n": f"{len(checks)}",
        "verdict": "yes" if verdict else "no",
        "steps": f"{steps:,}",
        "seconds": f"{secs:.1f}",
        "us_per_step": f"{secs / steps * 1e6:.0f}",
    }


def check_figures(entries, outdir=None) -> tuple:
    """:func:`sam.analysis.paper.check_figures` of ``entries`` against their stored runs in ``outdir``
    (:func:`sam.book.runstore.runs_for`; integrated without a build, ``outdir=None``)."""
    return paper.check_figures(entries, runs=runstore.runs_for(entries, outdir))


def messages_table(checks, outdir=None) -> tuple:
    """``(headers, rows)``: for each check that did not complete, what the (patched) listing printed and what
    ``sam`` prints for the same catalogue figure (its stored run in ``outdir``, :mod:`sam.book.runstore`)."""
    late = [c for c in _checks(checks) if c.status != "completed"]
    runs = runstore.runs_for([get_entry(c.figure_id) for c in late], outdir)
    rows = [
        (
            page_link(c.figure_id, {c.figure_id: c.title}),
            " / ".join(c.stdout.strip().splitlines()),
            runs[c.figure_id].message,
        )
        for c in late
    ]
    return ["figure", "the listing prints (patched)", "sam prints"], rows


def findings_table(findings) -> tuple:
    """``(headers, rows)``: one row per :class:`sam.analysis.paper.ListingFinding`
    (:func:`~sam.analysis.paper.reader_today`)."""
    findings = tuple(findings)
    if not all(isinstance(f, paper.ListingFinding) for f in findings):
        raise ValueError(f"findings must be sam.analysis.paper.ListingFinding objects (got {findings!r})")
    return (
        ["", "what", "observed in this build", "confirmed"],
        [(f"`{f.name}`", f.claim, f.observed, _yes(f.confirmed)) for f in findings],
    )


def pivot_message(figure_id: str, outdir=None) -> str:
    """The message ``sam`` prints for a catalogue figure (its stored run in ``outdir``), after its id and title, as a
    literal block (what a program prints is shown as printed, not as prose)."""
    e = get_entry(figure_id)
    return f"`{e.id}` ({e.title}) prints:\n\n```text\n{runstore.runs_for([e], outdir)[e.id].message}\n```"


def write_report(outdir, checks, findings) -> Path:
    """Write the checks and the findings to ``<outdir>/``:data:`REPORT_FILE`
    (:func:`sam.analysis.paper.write_program1_report`); returns the path."""
    path = Path(outdir) / REPORT_FILE
    paper.write_program1_report(path, _checks(checks), findings)
    return path


def closing_values(path, seconds: float) -> dict:
    """What the notebook's closing sentence pastes (glue key without the ``paper_code/`` prefix): how long the page
    took (``seconds``, >= 0), the results being saved at ``path``."""
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or not seconds >= 0:
        raise ValueError(f"seconds must be a number >= 0 (got {seconds!r})")
    return {"seconds": f"{seconds:.0f}"}
