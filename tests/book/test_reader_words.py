"""Reader's words: no module path, file name, tool name or history of the book in the prose of a chapter.

The prose is what a reader reads: the text of each page's article, without its code (cell inputs, ``<pre>``
blocks, the collapsed parameters). Checked in the built HTML when there is one (every page but the methods
appendix and the provenance page, which may name code; the derivation appendices keep their code pointers in one
collapsed block each), and always in the chapters' own Markdown (notebook templates, link targets and MyST roles
left out).
"""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser

import pytest

import buildkit
from browserkit import book_pages
from sam.book.catalogue import REPO_ROOT

HTML = REPO_ROOT / "_build" / "html"
NOTEBOOKS = REPO_ROOT / "notebooks"

#: What prose must not contain: (what it is, pattern).
PATTERNS = (
    ("a module path", r"\bsam\.[a-z_]+(?:\.[A-Za-z_]+)*"),
    ("a file name", r"[\w<>-]+\.(?:json|py|ipynb|ya?ml|npz)\b"),
    ("a file name", r"<id>"),
    ("a tool name", r"\bmyst-nb\b|\bpapermill\b|\bglue\b|\bnbclient\b"),
    ("the book's history", r"earlier edition|typed (?:in|by hand)|earlier version of this book"),
    # how the reader would run it is code: a command line (or an option of one) stands in a collapsed block
    (
        "a command line",
        r"\bpython -m sam\b|\bmake (?:book|test|check|lab|explore|pdf|baselines)\b|(?<![\w-])--[a-z][\w-]+",
    ),
    ("talk of the build", r"\b(?:this|the) build (?:cannot|can't|could not|did)\b|\bcomputed in this build\b"),
    ("a raw boolean", r":\s*(?:True|False)\b"),
    # maths outside MathJax (the built pages' typeset maths is left out of the prose, see _Prose)
    ("an ASCII formula", r"<=|>=|!=|[\w')\]]\^[-+\d({]|\bkg m\^"),
    ("a number in e-notation", r"(?<![\w.])[+-]?\d+(?:\.\d+)?e[+-]?\d+(?!\w|\.\d)"),
    # a case said in ASCII ("mu = 21 at +90 deg"): the reader's label is "μ = 21, θ₀ = +90°" (sam.analysis.vocabulary.
    # case_label); ids, file names and command lines (code) keep ASCII
    ("an ASCII case label", r"\bmu\*? = [-+]?\d|\btheta_?0 = [-+]?\d|\bat [-+]\d+(?:\.\d+)? deg\b"),
    # a quantity by its code name ("r_max = 1.021 r0", "t_end", "theta0 in deg"): the reader reads r_max, r₀, θ₀ typeset
    # (MathJax, left out of the prose) or in words; ids, file names and command lines (code) keep the names
    (
        "a code name for a symbol",
        r"(?<![\w.-])(?<!% of )(?:r_?0|r_(?:min|max)|theta_?0|thetadot_?0|rdot_?0|t_(?:end|max))(?![\w-])",
    ),
    # a unit in ASCII beside typeset ones ("0.08 1/s" where the ledger writes s⁻¹, like m/s² and kg m²): one spelling
    ("an ASCII unit", r"(?<![\w/.\-])1/s\b|\bm/s\^2\b|\bm\^2\b"),
    # a zero printed with a sign ("-0", "-0.0%"): a value rounded to nothing, printed raw
    ("a signed zero", r"(?<![\w.\-\u2212])[-\u2212]0(?:\.0+)?(?!\.?\d)"),
    # a number's sign as a hyphen ("θ₀ (°): -90" in a table beside "θ₀ = −90°" in its title): the book writes the
    # minus sign U+2212, as MathJax does; ids (pivot-mu2), dates, ranges and e-notation are not signs
    ("a hyphen for a minus sign", r"(?<![\w.\-/#\u2011\u2212+^{_])-\d"),
    # a quantity a line may break inside ("80" at a line's end, "s" starting the next, on a phone): the space between
    # a number and its unit is a no-break space; a percentage stands against its number ("1 %" beside "18.3%")
    ("a unit apart from its number", r"\d (?:s\u207b\u00b9|m/s\u00b2|m/s|mm|kg|m|s|J|rad)(?![\w\u207b\u00b2/])"),
    ("a percentage apart from its number", r"\d[ \u00a0]%"),
)
CASE_SENSITIVE = {"a raw boolean"}
RX = [(what, re.compile(p, 0 if what in CASE_SENSITIVE else re.I)) for what, p in PATTERNS]

#: Pages that may name code (book-relative stems): the methods appendix, which says how the book is computed in the
#: code's terms, and the provenance record, whose tables name the tools, their versions and the files as data. The
#: derivation appendices are checked: their code pointers stand in one collapsed block each (``sam-made``).
EXEMPT = {"methods", "provenance"}
#: No page is expected to fail: every page's prose is checked strictly (the last ones left open, the ledger's claim
#: entries, printed e-notation because ``typeset_numbers`` read a dropdown's four-backtick fence as a code block).


#: Patterns about maths, not applied inside code (an expression quoted from a program is code, not a formula).
MATH_PATTERNS = {
    "an ASCII formula",
    "a number in e-notation",
    "a signed zero",
    "an ASCII case label",
    "a code name for a symbol",
    "an ASCII unit",
    "a hyphen for a minus sign",
    "a unit apart from its number",
    "a percentage apart from its number",
}


#: Patterns of how a quantity is set (a unit held to its number, a percentage), which the built page applies to
#: all its text (sam.book.build.typography): checked on the built pages, not in the sources.
TYPOGRAPHY = {"a unit apart from its number", "a percentage apart from its number"}


def offences(text: str, code_free: str | None = None, *, source: bool = False) -> list:
    """``[(what, match, context)]`` of every pattern found in ``text``; the maths patterns in ``code_free`` (the
    same text without its code) when given; a ``source`` (a template's Markdown) is not checked for
    :data:`TYPOGRAPHY`."""
    out = []
    for what, rx in RX:
        if source and what in TYPOGRAPHY:
            continue
        searched = code_free if code_free is not None and what in MATH_PATTERNS else text
        for m in rx.finditer(searched):
            out.append((what, m.group(0), searched[max(0, m.start() - 40) : m.end() + 40].replace("\n", " ")))
    return out


def assert_catches(find, bad, good) -> None:
    """``find(text)`` (a list of what it found) finds something in every text of ``bad`` and nothing in ``good``."""
    for s in bad:
        assert find(s), s
    for s in good:
        assert not find(s), (s, find(s))


def test_the_patterns_catch_what_they_should_and_not_more():
    bad = [
        "computed by `sam.analysis.classify.within_radius`",
        "written to ledger.json",
        "each <id>.json",
        "pasted with myst-nb glue",
        "data in `book/claims.yml`",
        "run by papermill",
        "an earlier edition of this book stated",
        "Nothing on this page is typed by hand",
        "still growing: True",
        "r (mu - cos theta) <= r0 (mu - cos theta0)",
        "I_p = 6.85e-6 kg m^2",
        "agree to 1e-09",
        "mu != 1",
        "r theta'^2",
        "residual 7.83E-09",
        "the tolerance is 1e-06.",
        "r_min = 0.004998 m, -0.0% over the threshold",
        "3 of 4 cases fail: mu = 21 at +90 deg: closest return 0.0068",
        "nearest exactly periodic mu* = 20.789580",
        "launched at -90 deg",
        "(mu = 2.394, caption theta0 = 90 deg)",
        "theta0 = -0 deg",
        "a margin of \u22120.",
        "r_max = 1.021 r0",
        "the template's parameter mu (mass ratio), theta0 in deg",
        "time reached t_end",
        "the time span t_max",
        "From the command line: python -m sam pulleys",
        "an interrupted sweep resumes with --resume",
        "run make book first",
        "the build cannot read the article",
        "the one the Poincaré chapter computed in this build",
        "largest exponent 0.070 1/s",
        "linear damping on the string (γ = 0.1 1/s)",
        "g = 9.8 m/s^2",
        "μ = 1.173, θ₀ (°) -90, r from 0.2 m",
        "closest return (-0.567536)",
        "the run ends at 80 s",
        "an exponent of 0.281 s\u207b\u00b9",
        "within 1 % of the threshold",
        "known to 1\u00a0%",
    ]
    good = [
        "The mass reaches the pulley at 1.353\u00a0s, in 80 steps of 3 mmol.",
        "μ = 21, θ₀ = +90°",
        "Pujol et al. (2010)",
        "the seed paper's Program 1",
        'the paper\'s program prints "(1.0000% of r0)"',
        "True to its word, the orbit returns.",
        "6.85 × 10⁻⁶ kg m²",
        "wiki-mu1.173",
        "commit 12e45ab",
        "up to 1.5e",
        "the 2e edition",
        "\u22120.04% over the threshold",
        "μ = 21, θ₀ = +90°: closest return 0.0068",
        "θ = \u22120.5\u00a0rad, from 10-0 to 20-0, pivot-mu2 on 2026-12-24",
        "largest exponent 0.070\u00a0s⁻¹, g = 9.8\u00a0m/s²",
        "a speed of 1\u00a0m/s, a rate of 0.1\u00a0rad/s",
    ]
    assert_catches(offences, bad, good)


class _Prose(HTMLParser):
    """The text of ``<article>`` without code: ``pre``, ``script``, ``style`` and the cells' inputs."""

    SKIP_TAGS = frozenset({"pre", "script", "style", "mjx-assistive-mml"})
    SKIP_CLASSES = ("cell_input", "highlight", "sd-tab-set", "toggle-details")
    #: Whole class names left out: MathJax's maths (typeset, so never an ASCII formula) and a page's collapsed
    #: "how this page was made" block (``sam-made``), which may name code like the methods appendix.
    SKIP_TOKENS = frozenset({"math", "sam-made"})

    def __init__(self, math: bool = False, code: bool = True):
        self.keep_math = math
        self.keep_code = code
        super().__init__(convert_charrefs=True)
        self.stack = []  # (tag, skipping)
        self.in_article = 0
        self.parts = []
        self.inline = []  # the same text as the page sets it: inline elements run on, blocks on their own lines

    #: Elements that start a line of their own: between them a reader sees no space inside a line.
    BLOCKS = frozenset(
        {
            "p",
            "div",
            "li",
            "td",
            "th",
            "tr",
            "table",
            "dt",
            "dd",
            "h1",
            "h2",
            "h3",
            "h4",
            "h5",
            "h6",
            "br",
            "caption",
            "figcaption",
            "section",
            "blockquote",
            "summary",
            "details",
            "ul",
            "ol",
            "dl",
        }
    )

    VOID = frozenset(
        {
            "br",
            "img",
            "hr",
            "meta",
            "link",
            "input",
            "wbr",
            "source",
            "col",
            "area",
            "base",
            "embed",
            "param",
            "track",
        }
    )

    def handle_startendtag(self, tag, attrs):
        # ``<img ... />``: a start tag only (HTMLParser's default also calls handle_endtag, which would unwind the
        # stack to the article and leave the rest of the page unread)
        self.handle_starttag(tag, attrs)

    def handle_starttag(self, tag, attrs):
        if tag in self.BLOCKS:
            self.inline.append("\n")
        if tag in self.VOID:
            return
        a = dict(attrs)
        cls = a.get("class") or ""
        tokens = set(cls.split())
        inherited = bool(self.stack and self.stack[-1][1])
        if self.keep_math and "math" in tokens:  # (its "nohighlight" would match "highlight" below)
            skipping = inherited
        else:
            skipping = (
                inherited
                or tag in self.SKIP_TAGS
                or any(c in cls for c in self.SKIP_CLASSES)
                or bool(tokens & self.SKIP_TOKENS)
                or (tag == "code" and not self.keep_code)
            )
        self.stack.append((tag, skipping))
        if tag == "article":
            self.in_article += 1

    def handle_endtag(self, tag):
        if tag in self.BLOCKS:
            self.inline.append("\n")
        if tag in self.VOID or all(t != tag for t, _ in self.stack):
            return  # a void element's or a stray end tag: nothing was opened
        while self.stack:
            t, _ = self.stack.pop()
            if t == "article":
                self.in_article -= 1
            if t == tag:
                break

    def handle_data(self, data):
        if self.in_article and not (self.stack and self.stack[-1][1]):
            self.parts.append(data)
            self.inline.append(data)


def html_prose(path, math: bool = False, code: bool = True, inline: bool = False) -> str:
    """The prose of a built page; its maths left out, or kept as its TeX source when ``math``; its inline code
    left out unless ``code``. ``inline``: the text as a reader sees it set, inline elements run on and each block on
    a line of its own (the default joins every piece of text with a space)."""
    p = _Prose(math, code)
    p.feed(path.read_text(encoding="utf-8"))
    if inline:
        return re.sub(r"\n\s*", "\n", re.sub(r"[ \t\r\f\v]+", " ", "".join(p.inline))).strip()
    # white space folded, a no-break space kept: it is what holds a number to its unit (str.split() would fold it)
    return re.sub(r"[ \t\n\r\f\v]+", " ", " ".join(p.parts)).strip()


def _pages():
    if not (HTML / "index.html").exists():
        return []
    return sorted(p for p in (HTML / "book").rglob("*.html") if p.stem not in EXEMPT)


@pytest.mark.build
@pytest.mark.parametrize("page", [pytest.param(p, id=p.stem) for p in _pages()])
def test_built_page_prose_names_no_code(page):
    text = html_prose(page)
    assert len(text) > 50, f"{page.name}: no prose found"
    found = [f for f in offences(text, html_prose(page, code=False)) if f[0] not in TYPOGRAPHY]
    assert found == [], f"{page.name}: " + "; ".join(f"{w} {m!r} in ...{c}..." for w, m, c in found[:8])


@pytest.mark.build
@pytest.mark.parametrize("page", [pytest.param(p, id=p.stem) for p in _pages()])
def test_built_page_holds_each_number_to_its_unit(page):
    """Review 12: a phone's line ended on "80" and began the next with "s", and a percentage was "1 %" on one page
    and "18.3%" on the next. Read as the page sets its text (a pasted number and the unit after it run on; table
    cells apart), whichever door the text came by: the notebook's Markdown, a pasted value, a table, the ledger."""
    text = html_prose(page, code=False, inline=True)
    found = [f for f in offences(text, text) if f[0] in TYPOGRAPHY]
    assert found == [], f"{page.name}: " + "; ".join(f"{w} {m!r} in ...{c}..." for w, m, c in found[:8])


def test_the_inline_reading_runs_inline_elements_on_and_sets_blocks_apart(tmp_path):
    page = tmp_path / "p.html"
    page.write_text(
        '<article><p>up to <span class="pasted-text">80</span> s, (<span>1.5</span>%)</p>'
        "<table><tr><td>1.0</td><td>m</td></tr></table></article>",
        encoding="utf-8",
    )
    text = html_prose(page, code=False, inline=True)
    assert text == "up to 80 s, (1.5%)\n1.0\nm", text
    assert [m for w, m, _ in offences(text, text) if w in TYPOGRAPHY] == ["0 s"]


def test_the_prose_parser_reads_past_self_closed_images():
    p = _Prose()
    p.feed(
        '<article><p>before <img src="a.png" /> after</p><br/><p>the end, <span class="math">x^2</span>.</p>'
        "</p></article>"
    )
    assert " ".join(" ".join(p.parts).split()) == "before after the end, ."


def test_built_book_has_pages_to_check():
    buildkit.require((HTML / "index.html").exists(), "the book is not built (make book)")
    assert len(_pages()) >= 20


#: A collapsed "how this page was made" block (``sam-made``) of a template's Markdown, closed by a fence as long as
#: its opening one (it may hold code blocks of its own); it may name code, as the built pages' test lets it.
MADE_BLOCK = re.compile(r"^(`{3,})\{dropdown\}[^\n]*\n:class-container: sam-made\n.*?^\1[ \t]*$", re.S | re.M)


def _markdown_prose(src: str) -> str:
    src = MADE_BLOCK.sub(" ", src)
    src = re.sub(r"```.*?```", " ", src, flags=re.S)  # fenced blocks (directives' options, code)
    src = re.sub(r"\$\$.*?\$\$|\$[^$]+\$", " ", src, flags=re.S)  # maths (MathJax typesets it)
    src = re.sub(r"\]\([^)]*\)", "]", src)  # link targets
    src = re.sub(r"\{[\w:-]+\}`[^`]*`", " ", src)  # MyST roles (glue, ref, doc)
    src = re.sub(r"^\([\w-]+\)=\s*$", " ", src, flags=re.M)  # targets
    return src


def _templates():
    return sorted(p for p in NOTEBOOKS.glob("*.ipynb") if p.stem not in EXEMPT)


@pytest.mark.parametrize("nb", [pytest.param(p, id=p.stem) for p in _templates()])
def test_chapter_markdown_names_no_code(nb):
    cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
    text = "\n\n".join(_markdown_prose("".join(c["source"])) for c in cells if c["cell_type"] == "markdown")
    found = offences(text, re.sub(r"(`+).*?\1", " ", text, flags=re.S), source=True)
    assert found == [], f"{nb.name}: " + "; ".join(f"{w} {m!r} in ...{c}..." for w, m, c in found[:8])


def test_the_intro_page_names_no_code():
    found = offences(_markdown_prose((REPO_ROOT / "book" / "intro.md").read_text(encoding="utf-8")), source=True)
    assert found == [], found


# -- sentences built from parts read as sentences ---------------------------------------------------------------
#: Seams of text joined from parts: (what it is, pattern), found in the prose of every built page (maths kept).
SEAMS = (
    ("a colon after a sentence's end", r"[.;,]\s*:(?![/\d])"),
    ("a chain of labels", r":\s*verdict\s*:|:\s*(?:yes|no)\s*:"),
    ("an empty slot", r":\s*:(?!:)"),
)
SEAM_RX = [(what, re.compile(p, re.I)) for what, p in SEAMS]
#: A paragraph or list item that stops short: ends in an ellipsis outside a quotation.
SHORT_RX = re.compile(r"(?:\.\.\.|\u2026)\s*$")


def seams(text: str) -> list:
    return [
        (what, m.group(0), text[max(0, m.start() - 50) : m.end() + 30])
        for what, rx in SEAM_RX
        for m in rx.finditer(text)
    ]


def stopped_short(html: str) -> list:
    """The paragraphs and list items of ``html`` (table cells left out) whose text ends in an ellipsis (not a
    quotation's)."""
    import html as H

    out = []
    # a summary table's cell may shorten a claim (its full words are one link away, in the claim's entry)
    html = re.sub(r"<td\b.*?</td>", " ", html, flags=re.S)
    blocks = re.findall(r"<p\b[^>]*>(.*?)</p>", html, re.S)
    blocks += [b for b in re.findall(r"<li\b[^>]*>(.*?)</li>", html, re.S) if not re.search(r"<(?:p|li|ul|ol)\b", b)]
    for body in blocks:
        text = " ".join(H.unescape(re.sub(r"<[^>]+>", " ", body)).split())
        if SHORT_RX.search(text):
            out.append(text[-100:])
    return out


def test_the_seam_patterns_catch_what_they_should_and_not_more():
    bad = [
        "the derivation of these formulas.: paper-equations: verdict: reproduced",
        "yes: wiki-1: verdict: x",
        "singular or non-singular.: partly",
        "the value: : is",
    ]
    good = [
        "paper-equations (reproduced): the radial equation holds.",
        "see https://example.org",
        "at 10:30",
        "the claim’s own verdict reproduced",
        "“Nice.”: a quotation ends here",
    ]
    assert_catches(seams, bad, good)
    assert stopped_short("<p>the paper's curves change (a change of step size cannot …</p>")
    assert not stopped_short("<p>“The comparison images are almost exactly identical …”</p><li>done.</li>")


@pytest.mark.build
@pytest.mark.parametrize(
    "page", [pytest.param(p, id=p.relative_to(HTML).with_suffix("").as_posix()) for p in book_pages(HTML)]
)
def test_built_page_has_no_text_seams(page):
    found = seams(html_prose(page, math=True))
    short = stopped_short(page.read_text(encoding="utf-8"))
    assert found == [] and short == [], (
        f"{page.name}: "
        + "; ".join(f"{w} {m!r} in ...{c}..." for w, m, c in found[:6])
        + "".join(f"; stops short: ...{t}" for t in short[:4])
    )


def test_templates_write_prose_through_say():
    """Prose reaches a page through ``say`` (which typesets e-notation and keeps maths whole), never through a
    bare ``display(Markdown(...))``: the class of defect that left raw ``1e-09`` on the pulleys and two-masses
    pages."""
    bare = re.compile(r"display\(\s*Markdown\(")
    found = []
    for nb in sorted(NOTEBOOKS.glob("*.ipynb")):
        for cell in json.loads(nb.read_text(encoding="utf-8"))["cells"]:
            src = "".join(cell["source"]) if cell["cell_type"] == "code" else ""
            found += [f"{nb.name}: {line.strip()}" for line in src.splitlines() if bare.search(line)]
    assert not found, found


def _said(md: str) -> str:
    """The prose a reader sees of Markdown shown with ``say``: typeset, then its code blocks (as MyST pairs the
    fences), fence and option lines, maths, inline code and link targets left out."""
    from sam.book.pages.report import _code_blocks, typeset_numbers

    text = typeset_numbers(md)
    for start, end in reversed(_code_blocks(text)):
        text = text[:start] + text[end:]
    text = re.sub(r"^\s*(?:`{3,}|~{3,}|:{3,}|:[\w-]+:).*$", " ", text, flags=re.M)
    text = re.sub(r"\$\$.*?\$\$|\$[^$]+\$", " ", text, flags=re.S)
    return re.sub(r"(`+)[^`]*?\1|\]\([^)]*\)", " ", text)


def test_a_ledger_entry_said_prints_no_e_notation():
    """The ledger's claim entries are dropdowns (a four-backtick directive fence) holding tables and a dropdown of
    cases: their numbers, formatted ``:.2e`` and ``:g`` by the checks, reach the page typeset, not as e-notation
    (the case the built ledger page showed 584 times)."""
    from sam.book.chapters import ledger as P

    part = {
        "statement": "the radial equation",
        "rule": "universal",
        "criterion": "largest relative residual below 1e-06",
        "verdict": "reproduced",
        "cases": [{"name": "mu = 2", "ok": True, "detail": "residual 7.83e-09", "evidence": "ledger"}],
        "counterexample": "",
        "reason": "",
    }
    claim = {
        "id": "wiki-1",
        "source": "wikipedia",
        "verdict": "reproduced",
        "cite": "x",
        "where": "y",
        "wording": "quotation",
        "claim": "The equations hold.",
        "rule": "universal",
        "measured": {"tolerance": 1e-06, "n_states": 200, "n_mass_ratios": 3},
        "evidence": "ledger",
        "readings": [{"reading": "r", "reason": "why", "verdict": "reproduced", "parts": [part]}],
    }
    md = P.claim_markdown(claim, {})
    assert "1e-06" in md and "7.83e-09" in md  # the raw text has them: the test can fail
    assert "| 1e-06 |" in md.split("```\n", 2)[-1]  # and after the cases' dropdown closes (its fence, not code's)
    found = [o for o in offences(_said(md)) if o[0] == "a number in e-notation"]
    assert found == [], found


def test_a_case_is_labelled_one_way_in_typeset_symbols():
    """Reader-facing labels of a case read "μ = 21, θ₀ = +90°" (not "mu = 21 at +90 deg"): the ledger's cases, the
    catalogue's titles and the gallery's tables and captions say it with the one label function."""
    from sam.analysis.vocabulary import case_label
    from sam.book.build import structure
    from sam.book.catalogue import load_catalogue
    from sam.book.ledger import cases

    assert case_label(21, 90.0) == "\u03bc = 21, \u03b8\u2080 = +90\u00b0"
    assert case_label(1.173, -90.0) == "\u03bc = 1.173, \u03b8\u2080 = \u221290\u00b0"
    assert case_label(3, -0.0) == "\u03bc = 3, \u03b8\u2080 = +0\u00b0"  # never a signed zero
    for e in load_catalogue():
        assert cases.label(e) == case_label(e.mu, e.theta0)
        if "\u03b8\u2080" in e.title:  # a title that names the release says it as the label does
            assert e.title.startswith(case_label(e.mu, e.theta0)), (e.id, e.title)
    md = structure.gallery_markdown()
    found = [o for o in offences(_markdown_prose(md)) if o[0] == "an ASCII case label"]
    assert found == [], found[:4]


# -- link texts: a page is linked by the words a reader reads, never by an id or a file name ----------------------
def _ids() -> dict:
    """``{identifier: what it is}`` of every claim, figure and chapter, read from the book's own files (so the next
    id added is checked by itself)."""
    import yaml

    from sam.book.build.manifest import CHAPTERS_PATH
    from sam.book.catalogue import CATALOGUE_PATH, CLAIMS_PATH

    ids = {f["id"]: "a figure id" for f in yaml.safe_load(CATALOGUE_PATH.read_text(encoding="utf-8"))["figures"]}
    ids |= {c["id"]: "a claim id" for c in yaml.safe_load(CLAIMS_PATH.read_text(encoding="utf-8"))["claims"]}
    chapters = yaml.safe_load(CHAPTERS_PATH.read_text(encoding="utf-8"))
    ids |= {name: "a chapter's file name" for name in chapters["pages"]}
    ids |= {p.stem: "a chapter's file name" for p in NOTEBOOKS.glob("*.ipynb")}
    return ids


def _short_address(a) -> bool:
    """Whether the link ``a`` is the short address of the element it stands in: its target is the anchor of an
    element holding it (a ledger entry's heading links its own id, ``<details id="wiki-1"> ... <a href="#wiki-1">``),
    the one place an id is a link's text."""
    href = a.get("href") or ""
    return href.startswith("#") and len(href) > 1 and any(p.get("id") == href[1:] for p in a.parents)


def id_link_texts(html: str, ids: dict) -> list:
    """``[(what, text)]`` of every link in the article of ``html`` whose text is an identifier of ``ids``, but for
    a short address (:func:`_short_address`)."""
    from bs4 import BeautifulSoup

    article = BeautifulSoup(html, "html.parser").select_one("article") or BeautifulSoup(html, "html.parser")
    out = []
    for a in article.select("a"):
        text = " ".join(a.get_text().split())
        if text in ids and not _short_address(a):
            out.append((ids[text], text))
    return out


def test_the_link_text_check_catches_an_id_and_not_a_title():
    ids = {"wiki-mu21": "a figure id", "paper-radius": "a claim id", "pulleys": "a chapter's file name"}
    bad = [
        '<article><a href="wiki-mu21.html">wiki-mu21</a></article>',
        '<article><p>see <a href="ledger.html#paper-radius"><span>paper-radius</span></a></p></article>',
        '<article><a href="pulleys.html"> pulleys </a></article>',
        # an id linking another entry, or its own from outside it, is no short address
        '<article><details id="wiki-1"><summary><a href="#paper-radius">paper-radius</a></summary></details></article>',
        '<article><details id="paper-radius"></details><a href="#paper-radius">paper-radius</a></article>',
    ]
    good = [
        '<article><a href="wiki-mu21.html">μ = 21, θ₀ = +90°</a></article>',
        '<article><a href="pulleys.html">Massive pulleys</a> wiki-mu21</article>',
        '<article><details id="paper-radius"><summary>(<a href="#paper-radius">paper-radius</a>)</summary></details>'
        "</article>",
    ]
    assert_catches(lambda s: id_link_texts(s, ids), bad, good)


@pytest.mark.build
@pytest.mark.parametrize("page", [pytest.param(p, id=p.stem) for p in _pages()])
def test_no_link_of_a_built_page_reads_an_id(page):
    found = id_link_texts(page.read_text(encoding="utf-8"), _ids())
    assert found == [], f"{page.name}: {len(found)} links read an id: " + "; ".join(f"{w} {t!r}" for w, t in found[:8])


# -- plain text: a figure or a claim is named by its title in the prose and the tables, never by its id -------------
def _id_pattern(ids) -> re.Pattern:
    """A pattern of any of ``ids`` standing as a word: not part of a longer id ("wiki-mu2" in "wiki-mu2.394")."""
    alts = "|".join(re.escape(i) for i in sorted(ids, key=len, reverse=True))
    return re.compile(rf"(?<![\w.-])(?:{alts})(?![\w-]|\.\d)")


#: What is left out of the prose before looking for ids: code (cell inputs, ``pre``, ``code``), links (their text is
#: checked by :func:`id_link_texts`, their targets are not read), maths and scripts.
_NOT_PROSE = "pre, code, a, script, style, .cell_input, .math, mjx-container"


def _rerun_rows(article) -> list:
    """The rows of a figure page's parameters block that give the value a re-run types: the figure's id, beside its
    name for a re-run (``figure_id``). The one place a figure's id is the reader's word."""
    return [
        tr
        for section in article.select("section#parameters")
        for tr in section.select("tr")
        if any(c.get_text().strip() == "figure_id" for c in tr.select("code"))
    ]


def plain_ids(html: str, ids: dict) -> list:
    """``[(what, id, context)]`` of every identifier of ``ids`` standing as plain text in the article of ``html``:
    outside code, links, maths and the parameters block's re-run row (:func:`_rerun_rows`)."""
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(html, "html.parser")
    article = soup.select_one("article") or soup
    for tag in _rerun_rows(article) + article.select(_NOT_PROSE):
        tag.decompose()
    text = " ".join(article.get_text(" ").split())
    rx = _id_pattern(ids)
    return [(ids[m.group(0)], m.group(0), text[max(0, m.start() - 40) : m.end() + 30]) for m in rx.finditer(text)]


def _figure_and_claim_ids() -> tuple:
    """``(figure ids, claim ids)``, each ``{id: what it is}``, read from the book's own files (:func:`_ids`)."""
    ids = _ids()
    return (
        {k: v for k, v in ids.items() if v == "a figure id"},
        {k: v for k, v in ids.items() if v == "a claim id"},
    )


def test_the_plain_id_check_catches_an_id_in_prose_and_not_in_code_links_or_the_rerun_row():
    ids = {"wiki-mu2": "a figure id", "wiki-mu2.394": "a figure id", "paper-radius": "a claim id"}
    rerun = (
        '<section id="parameters"><table><tr><td><p>figure</p></td><td><p>wiki-mu2</p></td>'
        "<td><p><code>figure_id</code></p></td></tr></table></section>"
    )
    bad = [
        "<article><p>2 stay within (wiki-mu2.394, gallery) and more.</p></article>",
        "<article><table><tr><td>wiki-mu2</td><td>μ = 2</td></tr></table></article>",
        "<article><p>wiki-mu2: run backwards.</p></article>",
        "<article><p>as the ledger judges them (paper-radius).</p></article>",
        # the re-run row is exempt only in the parameters block, and only the row that names figure_id
        "<article><table><tr><td>wiki-mu2</td><td><code>figure_id</code></td></tr></table></article>",
        f"<article>{rerun}<p>and wiki-mu2 again</p></article>",
    ]
    good = [
        '<article><p>see <a href="wiki-mu2.394.html">μ = 2.394, θ₀ = +90°</a>.</p></article>',
        "<article><pre>sam figure wiki-mu2</pre><p>run <code>wiki-mu2.394</code></p></article>",
        '<article><div class="cell_input">x = "wiki-mu2"</div></article>',
        f"<article>{rerun}</article>",
        "<article><p>wiki-mu2x and xwiki-mu2 and wiki-mu2-heart</p></article>",
        "<p>wiki-mu2 outside the article</p><article><p>prose</p></article>",
    ]
    assert_catches(lambda s: plain_ids(s, ids), bad, good)
    # "wiki-mu2" in "wiki-mu2.394" is the longer id, found once
    assert [i for _, i, _ in plain_ids(bad[0], ids)] == ["wiki-mu2.394"]


def _all_book_pages():
    return [pytest.param(p, id=p.relative_to(HTML).with_suffix("").as_posix()) for p in book_pages(HTML)]


@pytest.mark.build
@pytest.mark.parametrize("page", _all_book_pages())
def test_no_figure_id_stands_as_plain_text_in_a_built_page(page):
    """Every page, the provenance record included: its table of executed notebooks names each page by its title (a
    link); a figure's id is the reader's word only where a re-run types it (the parameters block's re-run row)."""
    figures, _ = _figure_and_claim_ids()
    found = plain_ids(page.read_text(encoding="utf-8"), figures)
    assert found == [], f"{page.name}: {len(found)} figure ids as plain text: " + "; ".join(
        f"{i!r} in ...{c}..." for _, i, c in found[:6]
    )


@pytest.mark.build
def test_no_claim_id_stands_as_plain_text_in_the_built_book():
    """A claim is named by its reader title, a link to its ledger entry; its id is a link's text only in the
    entry's own heading, where it is the entry's short address (a link to the entry's anchor)."""
    buildkit.require((HTML / "index.html").exists(), "the book is not built (make book)")
    _, claims = _figure_and_claim_ids()
    found = {p.name: n for p in book_pages(HTML) if (n := len(plain_ids(p.read_text(encoding="utf-8"), claims)))}
    assert found == {}, found
    # each entry's heading on the ledger page holds its short address: its id, a link to the entry's own anchor
    from bs4 import BeautifulSoup
    from docutils.nodes import make_id

    ledger = BeautifulSoup((HTML / "book" / "generated" / "ledger.html").read_text(encoding="utf-8"), "html.parser")
    short = {
        c: [(a.get("href"), a.get_text()) for a in ledger.select(f'details[id="{make_id(c)}"] > summary a')]
        for c in claims
    }
    assert {c: links for c, links in short.items() if links != [(f"#{make_id(c)}", c)]} == {}


# -- symbols and units as the reader reads them: μ, γ, θ₀, °, not their ASCII names ---------------------------------
#: An ASCII name of a symbol or a unit in prose ("for every other mu", "damping rate gamma", "from rest at 90 deg",
#: a column "return angle (deg)", "mu=3"): the reader reads μ, γ, θ₀ and ° (typeset, or as Unicode). Ids ("wiki-mu21"),
#: maths ("\mu"), code and the parameters block (whose units are what a re-run types) keep the ASCII.
SYMBOL_RX = re.compile(
    r"(?<![\w\\.\-])mu(?:\s*=|(?![\w\-.*(]))|(?<![\w\\.\-])(?:gamma|theta_?0)(?![\w\-(])|(?<![\w\-])deg(?:/s)?(?![\w\-])",
    re.I,
)
#: Pages whose prose another piece of work owns (open there; each is expected to fail until it is fixed).
SYMBOL_OPEN: set = set()  # none open: the Pujol comparison's quantities say "(°)", its releases "53.5°"


def ascii_symbols(html: str) -> list:
    """``[(match, context)]`` of every ASCII symbol or unit name (:data:`SYMBOL_RX`) in the prose of the article of
    ``html``: outside code, maths, scripts and the parameters block."""
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(html, "html.parser")
    article = soup.select_one("article") or soup
    for tag in article.select("section#parameters, pre, code, script, style, .cell_input, .math, mjx-container"):
        tag.decompose()
    text = " ".join(article.get_text(" ").split())
    return [(m.group(0), text[max(0, m.start() - 40) : m.end() + 30]) for m in SYMBOL_RX.finditer(text)]


def test_the_symbol_check_catches_ascii_names_and_not_ids_maths_code_or_parameters():
    bad = [
        "<article><p>for every other mu the SAM is non-integrable</p></article>",
        "<article><p>(mu from the gallery, from rest at 90 deg)</p></article>",
        "<article><p>a linear damping rate gamma chosen here</p></article>",
        "<article><table><tr><th>return angle (deg)</th></tr></table></article>",
        "<article><p>the rate (deg/s) and mu=3 and theta0 here</p></article>",
    ]
    good = [
        "<article><p>μ = 21, θ₀ = +90°, γ chosen here</p></article>",
        '<article><p>see <a href="wiki-mu21.html">wiki-mu21</a> and pivot-mu3-heart, a degree</p></article>',
        '<article><p><span class="math">\\(\\mu\\)</span> and <code>mu = 0.9</code></p>'
        "<pre>theta0 = 90</pre></article>",
        '<article><section id="parameters"><table><tr><td>90.0 deg</td></tr></table></section></article>',
        "<article><p>the return angle (°)</p></article>",
    ]
    assert_catches(ascii_symbols, bad, good)


def _page_params(open_pages, reason, keep=lambda page: True):
    """The built pages as test parameters (``keep``: which ones), those of ``open_pages`` marked strict xfail with
    ``reason``: a page that passes again is noticed."""
    return [
        pytest.param(
            p,
            id=p.relative_to(HTML).with_suffix("").as_posix(),
            marks=[pytest.mark.xfail(strict=True, reason=reason)] if p.stem in open_pages else [],
        )
        for p in _pages()
        if keep(p)
    ]


def _symbol_params():
    return _page_params(SYMBOL_OPEN, "open: this page's prose is owned elsewhere")


@pytest.mark.build
@pytest.mark.parametrize("page", _symbol_params())
def test_built_page_prose_writes_symbols_and_units_typeset(page):
    found = ascii_symbols(page.read_text(encoding="utf-8"))
    assert found == [], f"{page.name}: " + "; ".join(f"{m!r} in ...{c}..." for m, c in found[:8])


#: Pages whose images have no words for their alt text yet (strict xfail: a page that passes again is noticed). None:
#: the landing page pastes its own picture with ``glue:figure`` and ``:alt:``, the gallery shows each figure page's
#: image with ``{image}`` and ``:alt:`` (a ``glue:any`` paste from another page gets none), and the pulleys and
#: two-mass pages show each panel so (``panelimages.glue_panel_images``).
ALT_OPEN: set = set()

_IMG = re.compile(r"<img\b[^>]*>")
_ALT = re.compile(r'\balt="([^"]*)"')


def image_alts_that_are_paths(html: str) -> list:
    """The ``alt`` texts of the article's images that are a file's path or name (what a screen reader reads out,
    or a failed image shows, when the cell gave none), or missing."""
    m = re.search(r"<article\b.*?</article>", html, re.S)
    bad = []
    for tag in _IMG.findall(m.group(0) if m else html):
        alt = _ALT.search(tag)
        text = alt.group(1) if alt else None
        if text is None or not text.strip() or "_images/" in text or re.search(r"\.(png|svg|jpe?g)$", text):
            bad.append(text)
    return bad


def test_the_alt_check_catches_paths_and_not_words():
    bad = [
        '<article><img alt="../../_images/955d65.png" src="../../_images/955d65.png" /></article>',
        '<article><img src="x.png"></article>',
        '<article><img alt="" src="x.png"></article>',
    ]
    good = ['<article><img alt="The rebuilt figure: this orbit" src="../../_images/955d65.png" /></article>']
    assert all(image_alts_that_are_paths(h) for h in bad) and not any(image_alts_that_are_paths(h) for h in good)


def _alt_params():
    return _page_params(ALT_OPEN, "open: pasted images get no alt text", lambda p: "<img" in p.read_text("utf-8"))


@pytest.mark.build
@pytest.mark.parametrize("page", _alt_params())
def test_every_image_of_a_built_page_has_words_for_its_alt_text(page):
    """Every figure had its file path as alt text ("../../_images/4636c9ba….png"): each image cell of a template
    says in words what its figure shows (cell metadata ``mystnb: image: alt``)."""
    bad = image_alts_that_are_paths(page.read_text(encoding="utf-8"))
    assert bad == [], f"{page.name}: {len(bad)} images without words: {bad[:3]}"


#: A word set as a subscript in italics, ``r_{max}``: MathJax sets it as the product m·a·x; the book writes
#: ``r_{\\max}``, ``t_{\\mathrm{end}}`` (upright), as ``t_{\\max}`` everywhere. The paper's own caption format
#: (``sam/core/figures.py``, the listing) keeps its ``t_{max}``: it is the paper's.
ITALIC_WORD_SUBSCRIPT = re.compile(r"_\{\{?(?:min|max|end)\}")


def test_no_word_is_set_as_an_italic_subscript():
    """Review 10: table headers and captions wrote $t_{end}$, $r_{min}$, $r_{max}$ beside $t_{\\max}$."""
    sources = [
        *sorted(NOTEBOOKS.glob("*.ipynb")),
        *sorted((REPO_ROOT / "book").glob("*.md")),
        *sorted((REPO_ROOT / "sam" / "book").rglob("*.py")),
    ]
    found = [
        f"{p.relative_to(REPO_ROOT)}:{k}: {line.strip()[:80]}"
        for p in sources
        for k, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
        if ITALIC_WORD_SUBSCRIPT.search(line)
    ]
    assert found == [], "\n".join(found)
    assert ITALIC_WORD_SUBSCRIPT.search("$r_{max}$") and ITALIC_WORD_SUBSCRIPT.search('f"$r_{{max}}$"')
    assert not ITALIC_WORD_SUBSCRIPT.search("$r_{\\max}$ $t_{\\mathrm{end}}$")
