"""The landing page's chapter module (sam.book.chapters.findings) and the ledger's anchors
(sam.book.chapters.ledger)."""

from __future__ import annotations

import json
import re
from types import SimpleNamespace

import pytest

from sam.analysis import robustness as RB
from sam.book.build.typography import glued_at_seam
from sam.book.catalogue import REPO_ROOT
from sam.book.chapters import findings as FC
from sam.book.chapters import ledger as P
from sam.book.ledger.rules import PARTLY, REFUTED, REPRODUCED, UNTESTABLE


def _claim(cid, verdict, source="seed", text=None, counterexample="", statement="s", cases=()):
    """A claim as ``ledger.json`` holds it: one reading of one part (``statement``, its ``cases``)."""
    part = {
        "statement": statement,
        "rule": "universal",
        "criterion": "c",
        "verdict": verdict,
        "cases": list(cases),
        "counterexample": counterexample,
        "reason": "",
    }
    return {
        "id": cid,
        "source": source,
        "verdict": verdict,
        "cite": "x",
        "where": "y",
        "wording": "quotation",
        "claim": text or f"What {cid} says.",
        "rule": "universal",
        "check": "a check",
        "measured": {},
        "evidence": "analysis",
        "readings": [{"reading": "r", "reason": "why", "verdict": verdict, "parts": [part]}],
    }


LEDGER = {
    "sources": {"seed": "the paper"},
    "claims": [
        _claim("wiki-5", REPRODUCED, "wikipedia"),
        _claim(
            "paper-radius",
            REFUTED,
            text="For bounded cases we see that the radius is equal to or less than one "
            "radius unit, and this sentence goes on for a long while after that.",
            counterexample="wiki-mu1.173: r_max = 4.28 r0 (page: wiki-mu1.173)",
        ),
        _claim("pujol-x", REFUTED, "pujol2010"),
        {**_claim("wiki-4", PARTLY, "wikipedia"), "wording": "summary"},
        _claim("paper-nice", UNTESTABLE),
    ],
}
ENTRIES = [
    SimpleNamespace(id=i, title=t)
    for i, t in (("wiki-mu21", "\u03bc = 21"), ("paper-mu8.9", "\u03bc = 8.9"), ("paper-mu8.6", "\u03bc = 8.6"))
]


def _study(verdict):
    return {
        "verdict": verdict,
        "converged": RB.NONSINGULAR,
        "exit_text": "",
        "inputs": {"dt": 0.001, "t_max": 80.0},
        "steps": [{"dt": 0.001, "status": "completed", "t_end": 79.999}],
    }


STUDIES = {"wiki-mu21": _study(RB.ROBUST), "paper-mu8.9": _study(RB.ARTEFACT), "paper-mu8.6": _study(RB.UNDECIDABLE)}


def test_claim_anchor_is_the_id_sphinx_gives_and_refs_point_at_it():
    assert P.claim_anchor("wiki-5") == "wiki-5"
    assert P.claim_anchor("paper-latter-singular") == "paper-latter-singular"
    # linked by its reader title (book/claims.yml), never its id; a claim the file does not hold by its id
    assert P.claim_ref("wiki-5") == "{ref}`non-singular orbits exist <wiki-5>`"
    assert P.claim_ref("wiki-5", "these") == "{ref}`these <wiki-5>`" and P.claim_ref("x-1") == "{ref}`x-1 <x-1>`"
    with pytest.raises(ValueError):
        P.claim_anchor("--")


def test_page_references_become_links():
    # a figure page by its title, never its id
    assert (
        P.page_links("r = 4 (page: wiki-mu1.173)")
        == "r = 4 (page: [\u03bc = 1.173, \u03b8\u2080 = \u221290\u00b0](wiki-mu1.173.ipynb))"
    )
    # another page by its own title (an empty link text, which Sphinx fills with the page's heading)
    assert P.page_links("r = 4 (page: pulleys)") == "r = 4 (page: [](pulleys.ipynb))"
    assert P.page_links("x (page: ledger)") == "x (this page)"
    assert P.page_links("no page here") == "no page here"


def test_each_claim_is_a_collapsed_dropdown_with_its_anchor_and_linked_pages():
    md = P.claim_markdown(LEDGER["claims"][1], LEDGER["sources"])
    lines = md.splitlines()
    assert lines[0].startswith(
        "::::{dropdown} **the radius never exceeds r\u2080** ({ref}`paper-radius <paper-radius>`) \u00b7 *refuted* "
        "\u00b7 For bounded cases"
    )  # its id is its short address: a link to the entry's own anchor
    seen = re.sub(r"\{ref\}`([^`]*) <[^>]*>`", r"\1", lines[0])  # what the reader sees of the heading
    assert lines[0].endswith("\u2026") and len(seen) < 140
    assert lines[1] == ":name: paper-radius"
    assert lines[-1] == "::::"
    assert (
        "(page: [\u03bc = 1.173, \u03b8\u2080 = \u221290\u00b0](wiki-mu1.173.ipynb))" in md
        and "(page: wiki-mu1.173)" not in md
    )
    assert ":open:" not in md  # collapsed


def test_a_claim_that_quotes_code_keeps_its_entry_and_anchor():
    """paper-nice-4.177 quotes a line of the paper's program as code: its entry's title holds a backtick, which a
    backtick fence's info string cannot (the entry was left unparsed, its anchor and the next claim's undefined)."""
    from markdown_it import MarkdownIt
    from mdit_py_plugins.colon_fence import colon_fence_plugin

    claim = dict(LEDGER["claims"][4], id="paper-nice-4.177", claim="`mu        = 0.9#4.177 is a nice one.`")
    md = P.claim_markdown(claim, LEDGER["sources"]) + "\n\n" + P.claim_markdown(LEDGER["claims"][0], LEDGER["sources"])
    tokens = MarkdownIt("commonmark").use(colon_fence_plugin).parse(md)
    heads = [t.info for t in tokens if t.type in ("fence", "colon_fence") and t.info.startswith("{dropdown} **")]
    short = [re.match(r" \(\{ref\}`([^ `]+) <([^>]+)>`\)", h.split("**")[2]).groups() for h in heads]
    assert short == [(i, P.claim_anchor(i)) for i in ("paper-nice-4.177", "wiki-5")], heads


def test_summary_table_links_every_claim_to_its_entry():
    table = P.verdict_list(LEDGER)
    for c in LEDGER["claims"]:
        assert P.claim_ref(c["id"]) in table
    assert P.contradicted_markdown(LEDGER).count("{ref}`") == 2
    assert "(page: [\u03bc = 1.173, \u03b8\u2080 = \u221290\u00b0](wiki-mu1.173.ipynb))" in P.contradicted_markdown(
        LEDGER
    )


def test_signed_zero_is_never_printed():
    assert P._num(-0.0) == "0" and P._num(-1.5) == "-1.5"


def test_verdict_sentence_counts_every_claim():
    s = FC.verdict_sentence(LEDGER)
    # it examines every claim and tests by computation the ones a computation can test (not "checks 5 claims by
    # computation", 1 of them not testable by computation)
    assert s.startswith(
        "The [claims ledger](ledger.ipynb) examines 5 claims and tests 4 by computation: **2 are refuted**"
    )
    assert f"1 partly {FC.PARTLY_GLOSS}" in s and "1 reproduced" in s
    assert s.endswith("; 1 is not testable by computation.")
    one = {"claims": LEDGER["claims"][1:2]}
    assert "examines 1 claim and tests all of them by computation: **1 is refuted**" in FC.verdict_sentence(one)


def test_each_refuted_claim_in_one_line_with_its_link():
    lines = FC.refuted_lines(LEDGER)
    assert len(lines) == 2
    # a claim whose first sentence is long is said by its title, the link (never by the statement the ledger
    # refuted, which read as the book's own finding), then what was found
    assert lines[0] == (
        "- {ref}`The radius never exceeds r\u2080 <paper-radius>` (the paper). Refuted: wiki-mu1.173: "
        "r_max = 4.28 r0 ([\u03bc = 1.173, \u03b8\u2080 = \u221290\u00b0](wiki-mu1.173.ipynb))."
    )
    assert "\n" not in lines[0]
    assert lines[1] == "- {ref}`Pujol-x <pujol-x>` (Pujol et al.): \u201cWhat pujol-x says.\u201d Refuted."
    assert FC.partly_line(LEDGER) == (
        "Partly (right in part, wrong in part): {ref}`every kind of motion occurs when M is heavier than m <wiki-4>` "
        "(Wikipedia, as summarised here)."
    )
    assert FC.partly_line({"claims": []}) is None


def _case(name, ok, detail, evidence):
    return {"name": name, "ok": ok, "detail": detail, "evidence": evidence}


#: Refuted claims as the ledger writes them: a long quotation whose first sentence is short, a one-sentence claim
#: too long to quote (the Pujol et al. claim, once cut to "...from the fall of a known mass, is..."), cases with
#: asides in brackets.
WHOLE = {
    "sources": {},
    "claims": [
        _claim(
            "paper-latter-singular",
            REFUTED,
            text="The latter set of comparison images exhibit singular motion. This is evidenced by the path leading "
            "to the center of the system.",
            statement="each is singular",
            cases=[
                _case(
                    "\u03bc = 1.173, \u03b8\u2080 = \u221290\u00b0",
                    False,
                    "completed at t = 79.999 s (threshold 0.01 r0; r_min = 0.7396 r0)",
                    "wiki-mu1.173",
                ),
                _case(
                    "\u03bc = 1.555, \u03b8\u2080 = \u221290\u00b0", False, "completed at t = 79.999 s", "wiki-mu1.555"
                ),
            ],
        ),
        _claim(
            "pujol-inertia-uncertainty",
            REFUTED,
            "pujol2010",
            text="The pulleys' moment of inertia, from the fall of a known mass, is $I_p = 6.85 \\times 10^{-6}$ kg "
            "m$^2$ with a relative uncertainty of about 1 %.",
            statement="the propagated uncertainty is about the stated 1 %",
            cases=[
                _case(
                    "relative uncertainty",
                    False,
                    "their formula propagates 0.183 (18.3%), against the stated 1%; "
                    "(context: I_p itself is consistent)",
                    "pulleys",
                ),
            ],
        ),
    ],
}


def _stops_short(line: str) -> bool:
    """A line that ends cut: an ellipsis anywhere, or no full stop at its end."""
    return "\u2026" in line or "..." in line or not line.endswith(".")


#: The landing notebook's words for the captions' caveat (the module places it and fills in how many fail).
CAVEAT = "A caveat: at the captions' parameters the paper's program runs the whole time for {figures}."


def test_the_notebook_gives_the_words_the_module_fills_in():
    cells = json.loads((REPO_ROOT / "notebooks" / "findings.ipynb").read_text(encoding="utf-8"))["cells"]
    src = "".join(next(c for c in cells if "sam-findings" in c["metadata"].get("tags", []))["source"])
    assert "A caveat: the captions' parameters do not give the runs the paper describes" in src
    assert "captions_caveat=CAPTIONS_CAVEAT" in src


def test_no_refuted_line_ends_cut_mid_sentence():
    """Each refuted claim's line is a whole short statement of what was found: the claim's first sentence quoted
    whole (or the statement the ledger refuted), then what the ledger found, from its cases; never cut mid-sentence
    (the Pujol et al. claim read "...from the fall of a known mass, is...")."""
    lines = FC.refuted_lines(WHOLE, captions_caveat=CAVEAT)
    assert lines == [
        "- {ref}`The latter comparison images are singular <paper-latter-singular>` (the paper): \u201cThe latter set "
        "of comparison images exhibit singular motion.\u201d Refuted: 2 of 2 cases fail, e.g. "
        "[\u03bc = 1.173, \u03b8\u2080 = \u221290\u00b0](wiki-mu1.173.ipynb): completed at t = 79.999 s. A caveat: at "
        "the captions' parameters the paper's program runs the whole time for both.",  # {figures}: how many fail
        "- {ref}`The pulleys' inertia, known to about 1% <pujol-inertia-uncertainty>` (Pujol et al.). Refuted: their "
        "formula propagates 0.183, against the stated 1% ([](pulleys.ipynb)).",
    ]
    assert not [line for line in lines if _stops_short(line)]
    # the lines of the old landing page stop short: the test can fail
    old = (
        "- {ref}`p <p>` (Pujol et al.): \u201cThe pulleys\u2019 moment of inertia, from the fall of a known "
        "mass, is\u2026\u201d"
    )
    assert _stops_short(old)


def test_no_refuted_line_of_the_built_ledger_ends_cut():
    from sam.book.catalogue import REPO_ROOT

    path = REPO_ROOT / "book" / "generated" / "ledger.json"
    if not path.exists():
        pytest.skip("the book is not built (book/generated/ledger.json missing)")
    ledger = json.loads(path.read_text(encoding="utf-8"))
    lines = FC.refuted_lines(ledger)
    assert len(lines) == sum(c["verdict"] in (REFUTED, "refuted where testable") for c in ledger["claims"]) > 0
    assert [line for line in lines if _stops_short(line) or "Refuted: " not in line] == []


def test_robustness_counts_and_sentence():
    assert FC.robustness_counts(ENTRIES, STUDIES) == {"n": 3, "robust": 1, "artefact": 1, "undecidable": 1}
    s = FC.robustness_sentence(ENTRIES, STUDIES)
    assert s.startswith("Of the 3 rebuilt figures, the outcome")
    assert "**1** is an *artefact of the paper's step* ([\u03bc = 8.9](paper-mu8.9.ipynb))" in s
    # the figure not decidable is named and linked, as the artefact is
    assert "**1** is *not decidable at this precision* ([\u03bc = 8.6](paper-mu8.6.ipynb))." in s
    # the words "singular" and "completed" are glossed where they are first used, with a link to their definition
    assert s.endswith("**1** is *not decidable at this precision* ([\u03bc = 8.6](paper-mu8.6.ipynb)).")
    # "singular" and "completed" are glossed where first used, "singular" linked to where it is defined
    assert "the outcome ([*singular*](../methods.md), reaching the pulley, or *completed*)" in s
    partial = FC.robustness_sentence(ENTRIES, {"wiki-mu21": STUDIES["wiki-mu21"]})
    assert partial.startswith("Of the 1 rebuilt figures studied (of 3)")
    assert FC.robustness_counts(ENTRIES, {}) is None
    assert "not part of this build" in FC.robustness_sentence(ENTRIES, {})


def _run(figure_id="paper-mu8.9", status="completed", t_end=79.999):
    """A stored run as :func:`sam.book.chapters.findings.load_run` returns it: a few turns from rest."""
    import numpy as np

    t = np.linspace(0.0, t_end, 801)
    return {
        "figure_id": figure_id,
        "t": t,
        "r": 1.0 - 0.5 * np.sin(t / t_end * np.pi) ** 2,
        "theta": -np.pi / 2 * np.cos(t),
        "status": status,
        "t_end": t_end,
        "mu": 8.9,
        "r0": 1.0,
        "theta0": -np.pi / 2,
        "rdot0": 0.0,
        "thetadot0": 0.0,
        "threshold": 0.01,
    }


def test_the_picture_is_an_artefact_else_undecidable_else_the_first():
    assert FC.picture_choice(ENTRIES, STUDIES) == "paper-mu8.9"
    assert FC.picture_choice(ENTRIES, {k: v for k, v in STUDIES.items() if k != "paper-mu8.9"}) == "paper-mu8.6"
    assert FC.picture_choice(ENTRIES, {}) == "wiki-mu21"
    md = FC.picture_markdown(ENTRIES, STUDIES, _run())
    assert md.startswith("::::{container} sam-landing-picture") and "[\u03bc = 8.9](paper-mu8.9.ipynb)" in md
    # pasted with words for its alternative text (a glue:any paste has none)
    assert f"```{{glue:figure}} {FC.PICTURE_KEY}\n:alt: The paper's program's run of \u03bc = 8.9" in md
    assert "glue:any" not in md


def _singular_study(exit_text="33.3938 s", agreement=8.956):
    return {
        **_study(RB.ARTEFACT),
        "converged": RB.SINGULAR,
        "exit_text": exit_text,
        "program_agreement": agreement,
        "pivot": False,
    }


def test_the_picture_alt_says_how_it_is_drawn_and_where_a_run_ends_at_the_pulley():
    alt = FC.picture_alt(_run(), _singular_study(), "\u03bc = 8.9")
    assert "up to 8.96 s, and faded after" in alt and "never reaches the pulley (it runs the full 80 s)" in alt
    assert "the orbit itself reaches it at 33.3938 s, marked by a black dot" in alt and "\n" not in alt
    # the numbers are the study's and the run's, not typed
    alt2 = FC.picture_alt(_run(status="singular", t_end=26.474), _singular_study("26.4735 s", 30.0), "x")
    assert "solid throughout" in alt2 and "stops at the pulley at 26.474 s" in alt2 and "26.4735 s" in alt2
    assert "orbit itself" not in FC.picture_alt(_run(), STUDIES["paper-mu8.9"], "x")
    # a completed run ran the full t_max of its study, as every page says (review 9: "runs to 79.999 s"); without a
    # study, the run's last step
    assert "79.999" not in alt and "(it runs to 79.999 s)" in FC.picture_alt(_run(), None, "x")


def test_the_picture_marks_the_singular_end_and_keeps_its_words_few_and_large():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def texts(fig):
        found = [t for t in fig.findobj(matplotlib.text.Text) if t.get_text().strip() and t.get_visible()]
        return {t.get_text(): t.get_fontsize() for t in found}

    fig = FC.picture_figure(_run(), _singular_study())
    got = texts(fig)
    assert "33.3938 s" in got and "\u03bc = 8.9" in got and "1 m" in got, got
    assert min(got.values()) >= 14, got  # shown 140 px wide on a phone: no small print
    dots = [ln for ln in fig.axes[0].lines if ln.get_marker() == "o"]
    assert len(dots) == 1 and list(dots[0].get_ydata()) == [0.0]  # at the pulley
    plt.close(fig)
    fig = FC.picture_figure(_run(), STUDIES["paper-mu8.9"])  # an orbit that does not end at the pulley: no dot
    assert [ln for ln in fig.axes[0].lines if ln.get_marker() == "o"] == [] and "33.3938 s" not in texts(fig)
    plt.close(fig)


def test_load_run_reads_the_figure_pages_stored_run(tmp_path):
    import numpy as np

    assert FC.load_run(tmp_path, "paper-mu8.9") is None
    run = _run()
    np.savez(tmp_path / "paper-mu8.9.npz", **{k: v for k, v in run.items() if k != "figure_id"})
    got = FC.load_run(tmp_path, "paper-mu8.9")
    assert got["status"] == "completed" and got["t_end"] == 79.999 and got["figure_id"] == "paper-mu8.9"
    assert np.array_equal(got["r"], run["r"])


def test_first_screen_blocks_in_order(tmp_path):
    f = FC.Findings(ENTRIES, LEDGER, STUDIES, _run())
    blocks = FC.findings_markdown(f)
    assert blocks[0].startswith("::::{container} sam-start")
    for _, target in FC.START_LINKS:
        assert f"]({target})" in blocks[0]
    assert "sam-landing-picture" in blocks[1]
    # the robustness finding first (it must fit a phone's first screen), then the ledger's
    assert blocks[2].startswith("Of the 3 rebuilt figures")
    assert blocks[3].startswith("The [claims ledger]") and blocks[3].endswith("The refuted ones:")
    assert blocks[4].count("\n") == 1  # two refuted claims, one line each
    assert blocks[5].startswith("Partly (right in part")
    assert "not part of this build" in FC.findings_markdown(FC.Findings(ENTRIES, None, {}))[2]


def test_load_reads_the_ledger_and_refuses_what_is_not_one(tmp_path):
    f = FC.load(tmp_path)
    assert f.ledger is None and f.studies == {} and len(f.entries) > 10
    (tmp_path / "ledger.json").write_text(json.dumps(LEDGER))
    assert FC.load(tmp_path).ledger == LEDGER
    (tmp_path / "ledger.json").write_text("[1, 2]")
    with pytest.raises(ValueError, match="not a claims ledger"):
        FC.load(tmp_path)


#: Stems of the words a verdict is said in: what remains of them once the homes' own words are taken out is a
#: second word for a verdict.
_VERDICT_STEMS = ("partly", "reproduc", "refut", "testable", "decid", "robust", "artefact", "artifact", "right")


def _without_homes_words(text: str) -> str:
    import re

    from sam.book.ledger.rules import VERDICTS

    text = re.sub(r"\]\([^)]*\)|<[^>]*>", "]", text)  # link targets are not read
    text = text.replace(FC.PARTLY_GLOSS, "")
    for word in sorted(VERDICTS + RB.VERDICTS, key=len, reverse=True):
        text = re.sub(re.escape(word), "", text, flags=re.IGNORECASE)
    return text.lower()


def test_every_verdict_word_the_landing_prints_is_a_homes_word():
    from sam.book.ledger.rules import REFUTED_TESTABLE, REPRODUCED_TESTABLE

    claims = [*LEDGER["claims"], _claim("a", REPRODUCED_TESTABLE), _claim("b", REFUTED_TESTABLE, statement="")]
    texts = FC.findings_markdown(FC.Findings(ENTRIES, {"sources": {}, "claims": claims}, STUDIES))
    one = {"wiki-mu21": STUDIES["wiki-mu21"]}
    texts += [FC.robustness_sentence(ENTRIES, one), FC.verdict_sentence({"claims": claims[1:2]})]
    left = [(stem, t) for t in texts for stem in _VERDICT_STEMS if stem in _without_homes_words(t)]
    assert left == []
    # the check finds the old words
    for old in (
        "3 partly right, partly refuted",
        "2 no computation can decide",
        "an artefact of the paper's time step",
    ):
        assert any(stem in _without_homes_words(old) for stem in _VERDICT_STEMS), old


def test_a_summary_is_said_to_be_one_and_never_quoted():
    summary = {**_claim("wiki-9", REFUTED, "wikipedia", text="Short summary."), "wording": "summary"}
    quoted = _claim("wiki-8", REFUTED, "wikipedia", text="Short words.")
    lines = FC.refuted_lines({"claims": [summary, quoted]})
    # a summary is neither quoted nor printed as prose (it read as the book's own finding): its title says it
    assert "(Wikipedia, as summarised here). Refuted" in lines[0] and "Short summary" not in lines[0]
    assert "\u201c" not in lines[0]
    assert "(Wikipedia): \u201cShort words.\u201d" in lines[1]
    partly = FC.partly_line({"claims": [{**summary, "verdict": PARTLY}, {**quoted, "verdict": PARTLY}]})
    assert "(Wikipedia, as summarised here);" in partly and partly.endswith("(Wikipedia).")


def test_every_refuted_line_has_one_shape_the_claim_first_then_the_finding():
    """The claim first (its title, a link, then its words between quotation marks or nothing), then the book's
    finding: never the claim's or a statement's words unquoted before "Refuted" (the pulleys' item read "...: the
    propagated uncertainty is about the stated 1%. Refuted: ...", which reads as the book's own finding)."""
    shape = re.compile(r"^- \{ref\}`[^`]+` \([^)]*\)(?:: \u201c[^\u201d]+\u201d|\.) Refuted[:.]")
    lines = FC.refuted_lines(WHOLE) + FC.refuted_lines(LEDGER)
    assert len(lines) == 4 and [line for line in lines if not shape.match(line)] == []
    old = "- {ref}`p <p>` (Pujol et al.): the propagated uncertainty is about the stated 1%. Refuted: 18.3%."
    assert not shape.match(old)


def test_the_caveat_comes_from_the_ledgers_cases():
    claim = json.loads(json.dumps(WHOLE["claims"][0]))
    assert FC.caveat(claim, CAVEAT).endswith("runs the whole time for both.")
    claim["readings"][0]["parts"][0]["cases"] = claim["readings"][0]["parts"][0]["cases"][1:]
    assert FC.caveat(claim, CAVEAT).endswith("for it.")  # counted from the failing cases, not typed
    for case in claim["readings"][0]["parts"][0]["cases"]:
        case["ok"] = True
    assert FC.caveat(claim, CAVEAT) == ""  # no failing case: nothing to explain
    assert FC.caveat(WHOLE["claims"][1], CAVEAT) == "" and FC.caveat(WHOLE["claims"][0]) == ""


def test_a_percentage_is_written_one_way():
    claim = _claim("pujol-x", REFUTED, "pujol2010", text="About 1 %.", statement="about the stated 1 %")
    claim["readings"][0]["parts"][0]["cases"] = [_case("c", False, "18.3%, against the stated 1 %", "pulleys")]
    (line,) = FC.refuted_lines({"claims": [claim]})
    # as the page writes it: the built page's rule (sam.book.build.typography) for every text of every page
    shown = glued_at_seam("", line)
    assert re.findall(r"\d+(?:\.\d+)?[ \u00a0]?%", shown) == ["1%", "18.3%", "1%"]
    assert glued_at_seam("", "$a % b$ and 2 %") == "$a % b$ and 2%"
