"""The landing page (``notebooks/findings.ipynb``, the book's root): what this book found, on the first screen.

The page runs with the conclusions, after the claims ledger, the robustness studies and the figure pages
(its ``reads`` in ``book/chapters.yml``, :mod:`sam.book.build.manifest`), and says in a few lines what they
found: the verdict counts of
the ledger, every refuted claim in one line, linked to its entry on the ledger page by its reader title (never its
id; a figure is linked by its title too), the
robustness verdicts of the figures (:mod:`sam.book.chapters.robustness`), one picture (:func:`picture_figure`: the
run of a figure whose outcome is an artefact of the paper's step, drawn from what its page stored, large enough to
read on a phone, with where the orbit itself ends marked when it ends at the pulley) and the "start here" links.
Every number is read from what the build wrote; :func:`load` reads it, the other functions return the
Markdown of one block. Nothing here computes a study or a verdict.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import NamedTuple

from sam.book.catalogue import load_catalogue
from sam.book.chapters import ledger as P
from sam.book.ledger.claims import LEDGER_FILE
from sam.book.ledger.rules import PARTLY, REFUTED, REFUTED_TESTABLE, REPRODUCED, REPRODUCED_TESTABLE, UNTESTABLE
from sam.book.pages.report import counted

__all__ = [
    "Findings",
    "load",
    "claim_link",
    "verdict_sentence",
    "refuted_lines",
    "caveat",
    "CAPTION_CLAIMS",
    "refuted_finding",
    "partly_line",
    "robustness_counts",
    "robustness_sentence",
    "source_name",
    "PARTLY_GLOSS",
    "picture_choice",
    "picture_markdown",
    "picture_figure",
    "picture_alt",
    "glue_picture",
    "load_run",
    "PICTURE_KEY",
    "start_links",
    "paper_sentence",
    "findings_markdown",
    "START_LINKS",
]

#: The "start here" links: (text, target page).
START_LINKS = (
    ("Conclusions", "conclusions.ipynb"),
    ("Paper vs here", "gallery.md"),
    ("Explorer", "explorer.ipynb"),
)


class Findings(NamedTuple):
    """What the page reads: the catalogue entries, the ledger (``None`` without one), the robustness studies
    (``{figure_id: study}``, only the figures the robustness chapter wrote for their current inputs) and the run of
    the pictured figure (:func:`load_run`; ``None`` without one: no picture)."""

    entries: list
    ledger: dict | None
    studies: dict
    run: dict | None = None


def load(outdir, catalogue=None) -> Findings:
    """The catalogue, ``<outdir>/ledger.json`` (``None`` when absent) and the studies of
    :func:`sam.book.chapters.robustness.load_studies` (``{}`` when absent or stale).

    Raises
    ------
    ValueError
        If the ledger file exists but is not a claims ledger.
    """
    from sam.book.chapters.robustness import load_studies

    entries = load_catalogue(catalogue)
    path = Path(outdir) / LEDGER_FILE
    ledger = None
    if path.exists():
        ledger = json.loads(path.read_text(encoding="utf-8"))
        if not (isinstance(ledger, dict) and isinstance(ledger.get("claims"), list)):
            raise ValueError(f"{path} is not a claims ledger (a dict with a 'claims' list)")
    studies = load_studies(outdir, entries)
    run = load_run(outdir, picture_choice(entries, studies)) if entries else None
    return Findings(entries, ledger, studies, run)


#: The run arrays and values of a figure page's stored run that the picture uses.
_RUN_KEYS = ("t", "r", "theta", "status", "t_end", "mu", "r0", "theta0", "rdot0", "thetadot0", "threshold")


def load_run(outdir, figure_id: str) -> dict | None:
    """The run a figure page drew, as it stored it (``<outdir>/<figure_id>.npz``, written with the page,
    :func:`sam.book.gate.artifacts.write_artifacts`): ``{"figure_id", "t", "r", "theta", "status", "t_end", "mu",
    "r0", "theta0", "rdot0", "thetadot0", "threshold"}`` (arrays, and plain values); ``None`` when the file is absent
    or holds no such run."""
    import numpy as np

    from sam.book.gate.artifacts import artifact_paths

    path = Path(artifact_paths(figure_id, outdir)["npz"])
    try:
        with np.load(path, allow_pickle=False) as z:
            run = {k: (z[k] if z[k].ndim else z[k][()].item()) for k in _RUN_KEYS}
    except (OSError, KeyError, ValueError):
        return None
    run["figure_id"] = figure_id
    return run


def claim_link(claim_id: str, capital: bool = False) -> str:
    """A reference to the claim's own entry on the ledger page (``ledger.html#<id>``,
    :func:`sam.book.chapters.ledger.claim_ref`), its text the claim's reader title (never its id), its first
    letter a capital when ``capital`` (at the start of a sentence)."""
    if not capital:
        return P.claim_ref(claim_id)
    title = P.claim_reader_title(claim_id)
    return P.claim_ref(claim_id, title[:1].upper() + title[1:])


def verdict_sentence(ledger: dict) -> str:
    """One sentence: how many claims the ledger examines, how many of them computation tests (every claim but the
    ones *not testable by computation*) and how many got each verdict (the refuted first, bold), each verdict in the
    ledger's own word (:data:`sam.book.ledger.rules.VERDICTS`; *partly* with a gloss)."""
    claims = ledger["claims"]
    n = {
        v: sum(c["verdict"] == v for c in claims)
        for v in (REPRODUCED, REFUTED, PARTLY, REPRODUCED_TESTABLE, REFUTED_TESTABLE, UNTESTABLE)
    }
    tested = len(claims) - n[UNTESTABLE]
    parts = [
        f"**{counted(n[REFUTED], 'is', 'are')} {REFUTED}**",
        f"{n[PARTLY]} {PARTLY} {PARTLY_GLOSS}",
        f"{n[REPRODUCED]} {REPRODUCED}",
    ]
    if n[REPRODUCED_TESTABLE]:
        parts.append(f"{n[REPRODUCED_TESTABLE]} {REPRODUCED_TESTABLE}")
    if n[REFUTED_TESTABLE]:
        parts.append(f"{n[REFUTED_TESTABLE]} {REFUTED_TESTABLE}")
    listed = ", ".join(parts[:-1]) + " and " + parts[-1]
    of = "all of them" if tested == len(claims) else f"{tested}"
    untested = f"; {counted(n[UNTESTABLE], 'is', 'are')} {UNTESTABLE}" if n[UNTESTABLE] else ""
    return (
        f"The [claims ledger](ledger.ipynb) examines {counted(len(claims), 'claim')} and tests {of} by "
        f"computation: {listed}{untested}."
    )


#: The plain-language gloss printed after the ledger's word *partly* (the word itself is the ledger's).
PARTLY_GLOSS = P.PARTLY_GLOSS

_SOURCE_NAMES = {
    "seed": "the paper",
    "wikipedia": "Wikipedia",
    "pujol2010": "Pujol et al.",
    "tufillaro1986": "Tufillaro",
    "project": "this book",
}


def source_name(claim: dict) -> str:
    """Whose claim it is, in a few words; "as summarised here" after the source when the ledger's text of the claim
    is the project's summary (its ``wording`` is not ``"quotation"``), not the source's words."""
    who = _SOURCE_NAMES.get(claim["source"], claim["source"])
    return who if claim.get("wording") == "quotation" else f"{who}, as summarised here"


def _short(text: str, n: int) -> str:
    from sam.book.pages.report import cut

    return cut(text, n, "\u2026")  # never inside a formula


def _top_clause(text: str) -> str:
    """``text`` up to its first ``"; "`` outside brackets and formulas (the first clause of a counterexample)."""
    depth, math = 0, False
    for i, ch in enumerate(text):
        if ch == "$":
            math = not math
        elif not math and ch in "([":
            depth += 1
        elif not math and ch in ")]":
            depth = max(0, depth - 1)
        elif not math and depth == 0 and text.startswith("; ", i):
            return text[:i]
    return text


def _no_asides(text: str) -> str:
    """``text`` without its bracketed asides at the top level (``"1.02 r0 (energy bound 1.05 r0)"`` is
    ``"1.02 r0"``); formulas left whole."""
    out, depth, math = [], 0, False
    for ch in text:
        if ch == "$":
            math = not math
        if not math and ch == "(":
            depth += 1
        elif not math and ch == ")" and depth:
            depth -= 1
            continue
        if depth == 0:
            out.append(ch)
    return " ".join("".join(out).split()).replace(" ,", ",").replace(" .", ".")


def _first_sentence(text: str) -> str:
    """``text``'s first sentence (up to its first ``". "`` outside formulas), with its full stop."""
    text = " ".join(text.split())
    math = False
    for i, ch in enumerate(text):
        if ch == "$":
            math = not math
        elif not math and text.startswith(". ", i):
            return text[: i + 1]
    return text


def _page_link(page: str) -> str:
    return "" if page in ("", "ledger") else f" ({P.page_link(page)})"


def refuted_finding(claim: dict) -> str:
    """What the ledger found against a refuted claim, in one short clause from its first refuted part: how many of
    its cases fail and the first that does (its numbers, a link to its page), or the counterexample's first clause
    when the part has no cases (a result that excludes every instance)."""
    parts = [p for p in claim["readings"][0]["parts"] if p["verdict"] == REFUTED]
    if not parts:
        return ""
    p = parts[0]
    fails = [cs for cs in p["cases"] if not cs["ok"]]
    if not fails:
        clause = _top_clause(" ".join(p["counterexample"].split()))
        pages = re.findall(r"\(page: ([A-Za-z0-9][A-Za-z0-9._-]*)\)", clause)
        return _no_asides(clause) + _page_link(pages[0] if pages else "")
    first = fails[0]
    page = _page_link(first["evidence"])
    detail = _no_asides(_top_clause(" ".join(first["detail"].split())))
    if len(p["cases"]) == 1:
        return detail + page
    name = first["name"]
    if page and P.figure_titles().get(first["evidence"]) == name:  # the case is the figure: its name is the link
        name, page = P.page_link(first["evidence"]), ""
    return f"{len(fails)} of {len(p['cases'])} cases fail, e.g. {name}: {detail}{page}"


#: The refuted claims whose refutation is about the captions' parameters (the ledger page's CAPTIONS_CLAIM;
#: the conclusions say the same, from the same cases: :func:`sam.book.chapters.conclusions.program1_sentence`).
CAPTION_CLAIMS = (P.CAPTIONS_CLAIM,)


def caveat(claim: dict, captions_caveat: str = "") -> str:
    """What the landing page says beside a refuted claim's finding so that a referee reads it right, from the
    ledger's own data: for a claim of :data:`CAPTION_CLAIMS` whose cases fail (the paper says its program stops
    early for these figures; the finding just before says each run completed), ``captions_caveat``, the page's
    words (a format string; its ``{figures}``, if any, is filled with how many fail: "it", "both" or "all 3");
    ``""`` otherwise. (The claim's other readings are on its entry, one link away: the first screen has no room.)"""
    if not (captions_caveat and claim["id"] in CAPTION_CLAIMS):
        return ""
    bad = P.failing_cases(claim)
    if not bad:
        return ""
    figures = "it" if len(bad) == 1 else ("both" if len(bad) == 2 else f"all {len(bad)}")
    return captions_caveat.format(figures=figures)


def refuted_lines(ledger: dict, width: int = 70, captions_caveat: str = "") -> list:
    """One Markdown list item per refuted claim (verdict *refuted* or *refuted where testable*), each of one shape:
    the claim first, its reader title linked to its ledger entry with whose claim it is, then its first sentence
    between quotation marks when the source's own words are quoted and that sentence is at most ``width``
    characters (a summary is never quoted, and never printed as if it were the book's words: its title says it),
    then the book's finding, "Refuted: ..." (:func:`refuted_finding`), then a :func:`caveat` (``captions_caveat``:
    the page's words for it). Every number is the ledger's; nothing is cut."""
    from sam.book.chapters.ledger import finish

    out = []
    for c in ledger["claims"]:
        if c["verdict"] in (REFUTED, REFUTED_TESTABLE):
            first = _first_sentence(c["claim"])
            quoted = c.get("wording") == "quotation" and len(first) <= width and not P.program_quote(c)
            says = f": \u201c{first}\u201d" if quoted else "."
            found = refuted_finding(c)
            word = REFUTED[:1].upper() + REFUTED[1:]
            tail = f" {word}: {finish(found)}" if found else f" {word}."
            more = caveat(c, captions_caveat)
            line = f"- {claim_link(c['id'], capital=True)} ({source_name(c)}){says}{tail}" + (
                f" {more}" if more else ""
            )
            out.append(line)
    return out


def partly_line(ledger: dict) -> str | None:
    """The claims judged *partly* right, each linked by its reader title with whose claim it is, in one line
    (separated by semicolons: a title may hold a comma); ``None`` when there are none."""
    partly = [c for c in ledger["claims"] if c["verdict"] == PARTLY]
    if not partly:
        return None
    return (
        f"{PARTLY[:1].upper() + PARTLY[1:]} {PARTLY_GLOSS}: "
        + "; ".join(f"{claim_link(c['id'])} ({source_name(c)})" for c in partly)
        + "."
    )


def robustness_counts(entries, studies) -> dict | None:
    """``{"n", "robust", "artefact", "undecidable"}`` over the entries with a study; ``None`` when none has one."""
    from sam.analysis import robustness as RB
    from sam.book.chapters.robustness import verdict_counts

    have = {e.id: studies[e.id] for e in entries if e.id in studies}
    if not have:
        return None
    c = verdict_counts(have)
    return {"n": len(have), "robust": c[RB.ROBUST], "artefact": c[RB.ARTEFACT], "undecidable": c[RB.UNDECIDABLE]}


def robustness_sentence(entries, studies) -> str:
    """One sentence on the figures: how many outcomes are robust, artefacts of the paper's step, not decidable (the
    words of :data:`sam.analysis.robustness.VERDICTS`), the artefacts and the undecidable ones linked, the outcome
    glossed where the page first names it (*singular*, linked to the methods appendix that defines it, or
    *completed*); or that the robustness studies are not part of this build."""
    from sam.analysis import robustness as RB

    c = robustness_counts(entries, studies)
    if c is None:
        return "The robustness studies of the figures are not part of this build."
    titles = P.figure_titles(entries)

    def which(verdict):
        ids = [e.id for e in entries if e.id in studies and studies[e.id]["verdict"] == verdict]
        return f" ({'; '.join(P.page_link(i, titles) for i in ids)})" if ids else ""

    of = (
        f"Of the {c['n']} rebuilt figures"
        if c["n"] == len(entries)
        else (f"Of the {c['n']} rebuilt figures studied (of {len(entries)})")
    )
    return (
        f"{of}, the outcome ([*singular*](../methods.md), reaching the pulley, or *completed*) of **{c['robust']}** is "
        f"[{RB.ROBUST}](robustness.ipynb), **{c['artefact']}** {'is an' if c['artefact'] == 1 else 'are each an'} "
        f"*{RB.ARTEFACT}*{which(RB.ARTEFACT)} "
        f"and **{c['undecidable']}** {'is' if c['undecidable'] == 1 else 'are'} *{RB.UNDECIDABLE}*"
        f"{which(RB.UNDECIDABLE)}."
    )


def picture_choice(entries, studies) -> str:
    """The figure the page shows: the first whose outcome is an artefact of the paper's step, else the first not
    decidable, else the catalogue's first."""
    from sam.analysis import robustness as RB

    for verdict in (RB.ARTEFACT, RB.UNDECIDABLE):
        for e in entries:
            if e.id in studies and studies[e.id]["verdict"] == verdict:
                return e.id
    return entries[0].id


#: Glue key of the landing picture (:func:`glue_picture`), pasted by :func:`picture_markdown`.
PICTURE_KEY = "findings/picture"
#: The picture's size (inches at 100 dpi): shown 140 to 330 px wide beside the findings (``book/_static/
#: sam-reader.css``), so its few words are set large (18 pt: 12 px or more on a phone's first screen).
PICTURE_FIGSIZE = (3.2, 2.7)
_BIG = 18


def _orbit_end(study: dict | None) -> str | None:
    """The time the orbit itself reaches the pulley (its exit time to its agreed digits, ``"33.3938 s"``) when its
    converged class is singular and it was not launched from the pivot; else ``None``."""
    from sam.analysis import robustness as RB

    if study is None or study.get("pivot") or study.get("converged") != RB.SINGULAR:
        return None
    return study["exit_text"]


def _solid_until(run: dict, study: dict | None) -> float | None:
    """The time the paper's curve follows the orbit (the study's ``program_agreement``), ``None`` when it does up
    to the end of the run (or there is no study): then the curve is solid throughout."""
    if study is None or study.get("program_agreement") is None:
        return None
    t = float(study["program_agreement"])
    return t if t < float(run["t_end"]) else None


def picture_figure(run: dict, study: dict | None = None, figsize=PICTURE_FIGSIZE, dpi=100):
    """The landing picture: the run a figure page drew (:func:`load_run`) in the paper's polar plot, made to be read
    small.

    The paper's conventions (sign flip, zero at the bottom, red) are kept; the curve is solid while the paper's
    program follows the orbit (the ``study``'s ``program_agreement``) and faded after; the energy bound of a start
    from rest is dashed. Where a run ends at the pulley it is marked: the drawn run's own end when its status is
    singular (its ``t_end``), and the orbit's when the study's converged class is singular (its exit time): a black
    dot at the pivot with the time beside it. Few words, set large: the mass ratio as title and one radius ring
    labelled in metres; the caption under the picture says the rest.

    Returns
    -------
    matplotlib.figure.Figure
        A pyplot figure (close it after use).
    """
    import matplotlib.pyplot as plt
    import numpy as np

    from sam.analysis.vocabulary import case_label
    from sam.core import figures as F

    t, r, th = np.asarray(run["t"]), np.asarray(run["r"]), F.PAPER_SIGN * np.asarray(run["theta"])
    fig = plt.figure(figsize=figsize, dpi=dpi)
    w, h = figsize
    side = 0.94 * h  # the polar disc fills the height; the title stands in the top left corner beside it
    ax = fig.add_axes([(w - side) / 2 / w, 0.03, side / w, side / h], projection="polar")
    ax.set_theta_zero_location(F.PAPER_ZERO_LOCATION)
    until = _solid_until(run, study)
    n = len(t) if until is None else int(np.searchsorted(t, until, side="right"))
    ax.plot(th[:n], r[:n], color=F.PAPER_COLOR, linewidth=1.6)
    if n < len(t):
        ax.plot(th[max(n - 1, 0) :], r[max(n - 1, 0) :], color=F.PAPER_COLOR, linewidth=0.8, alpha=F.FADED_ALPHA)
    r_top = 1.08 * float(np.max(r))
    if run["rdot0"] == 0 and run["thetadot0"] == 0 and run["mu"] - np.cos(run["theta0"]) > 0:
        grid = np.linspace(-np.pi, np.pi, 721)
        rb = F.zero_velocity_radius(grid, run["mu"], run["r0"], run["theta0"])
        ax.plot(F.PAPER_SIGN * grid, np.where(rb <= 1.5 * r_top, rb, np.nan), color=F.BOUND_COLOR, lw=1.2, ls="--")
    ax.set_rmax(r_top)
    ring = float(run["r0"]) if run["r0"] < r_top else r_top / 2
    ax.set_rticks([ring])
    ax.set_yticklabels([f"{ring:g} m"], fontsize=_BIG - 4)
    ax.set_rlabel_position(135)
    ax.set_xticks(np.radians(np.arange(0, 360, 90)))
    ax.set_xticklabels([])
    ax.grid(True, lw=0.8)
    ends = []
    if run["status"] == "singular":
        ends.append(f"{float(run['t_end']):.3f} s")
    orbit = _orbit_end(study)
    if orbit is not None and orbit not in ends:
        ends.append(orbit)
    if ends:
        ax.plot([0.0], [0.0], "o", ms=13, color="k", mec="w", mew=2, zorder=5)
        ax.annotate(
            " / ".join(ends),
            xy=(0.0, 0.0),
            xytext=(0.5, 0.5 + 0.22),
            textcoords="axes fraction",
            ha="center",
            va="bottom",
            fontsize=_BIG - 2,
            fontweight="bold",
            bbox=dict(boxstyle="round,pad=0.2", fc="w", ec="k", lw=1),
            arrowprops=dict(arrowstyle="-|>", color="k", lw=1.5),
            zorder=6,
        )
    fig.text(0.01, 0.99, case_label(run["mu"]), fontsize=_BIG, ha="left", va="top")
    return fig


def picture_alt(run: dict, study: dict | None, title: str) -> str:
    """The picture's alternative text, in words and the run's own numbers: which orbit, how the curve is drawn, and
    where a run ends at the pulley (one line, no Markdown)."""
    until = _solid_until(run, study)
    words = [f"The paper's program's run of {title} in the paper's polar plot"]
    if until is None:
        words.append("its curve solid throughout")
    else:
        words.append(f"its curve solid while it follows the orbit, up to {until:.2f} s, and faded after")
    words.append("the energy bound dashed")
    ends = []
    if run["status"] == "singular":
        ends.append(f"the run itself stops at the pulley at {float(run['t_end']):.3f} s")
    else:
        # a completed run ran the full t_max, in the one wording of every page (robustness.program_text)
        t_max = (study or {}).get("inputs", {}).get("t_max") if run["status"] == "completed" else None
        span = f"it runs the full {t_max:g} s" if t_max else f"it runs to {float(run['t_end']):.3f} s"
        ends.append(f"the run itself never reaches the pulley ({span})")
    orbit = _orbit_end(study)
    if orbit is not None:
        ends.append(f"the orbit itself reaches it at {orbit}, marked by a black dot at the pulley")
    return "; ".join([", ".join(words)] + ends) + "."


def glue_picture(f: Findings) -> bool:
    """Glue the landing picture (:func:`picture_figure` of ``f.run``) as :data:`PICTURE_KEY`, closing it; returns
    whether there was a run to draw (no picture without one)."""
    import matplotlib.pyplot as plt
    from myst_nb import glue

    if f.run is None:
        return False
    fig = picture_figure(f.run, f.studies.get(f.run["figure_id"]))
    glue(PICTURE_KEY, fig, display=False)
    plt.close(fig)
    return True


def picture_markdown(entries, studies, run: dict) -> str:
    """The landing picture (glued by :func:`glue_picture`, pasted with its alternative text :func:`picture_alt`) in
    a box of class ``sam-landing-picture`` (floated beside the findings), with a caption that says what it shows and
    links to the figure's page."""
    from sam.book.chapters.robustness import orbit_text, program_text

    fid = run["figure_id"]
    d = studies.get(fid)
    titles = P.figure_titles(entries)
    what = (
        f"The paper's program: {program_text(d)}; the orbit itself: {orbit_text(d)}."
        if d is not None
        else "The paper's program, rebuilt."
    )
    alt = picture_alt(run, d, titles.get(fid, fid))
    return "\n".join(
        [
            "::::{container} sam-landing-picture",
            f"```{{glue:figure}} {PICTURE_KEY}",
            f":alt: {alt}",
            "```",
            "",
            f"{P.page_link(fid, titles)}. {what}",
            "::::",
        ]
    )


def start_links(links=START_LINKS) -> str:
    """The "start here" links as one line of buttons (a paragraph of class ``sam-start``)."""
    items = " ".join(f"[{text}]({target})" for text, target in links)
    return "\n".join(["::::{container} sam-start", f"**Start here:** {items}", "::::"])


def paper_sentence() -> str:
    """What the seed paper concluded, said as the paper's, after the book's own findings."""
    return (
        "*Where this comes from*: the seed paper, *An Analysis of Wikipedia Accuracy: The Swinging Atwood's "
        "Machine*, checked Wikipedia's article on the swinging Atwood's machine with a simulation, judged its "
        "figures by eye and concluded that the article's claims are accurate. This book re-runs the paper and "
        "checks the claims of both by computation; [About this book](../intro.md) says what was re-run and how "
        "to read it."
    )


def findings_markdown(f: Findings, captions_caveat: str = "") -> list:
    """The blocks of the first screen, in order: the start links, the picture, the robustness sentence, the
    verdicts with the refuted claims (with ``captions_caveat``, the notebook's words, :func:`caveat`), the paper's
    own verdict (the two findings before the lists, so both fit a phone's first screen)."""
    blocks = [start_links()]
    if f.entries and f.run is not None:
        blocks.append(picture_markdown(f.entries, f.studies, f.run))
    blocks.append(robustness_sentence(f.entries, f.studies))
    if f.ledger is None:
        blocks.append("The claims ledger is not part of this build, so no verdicts are summarised here.")
    else:
        lines = refuted_lines(f.ledger, captions_caveat=captions_caveat)
        blocks.append(verdict_sentence(f.ledger) + (" The refuted ones:" if lines else ""))
        if lines:
            blocks.append("\n".join(lines))
        partly = partly_line(f.ledger)
        if partly:
            blocks.append(partly)
    blocks.append(paper_sentence())
    return blocks
