"""The built HTML book (_build/html): pages, images, links, offline.

These tests need the book built by ``make book`` (``python -m sam book build``).
Outside ``make test`` they skip when ``_build/html`` is absent; with ``CI`` or
``SAM_REQUIRE_BUILD=1`` in the environment (``make test`` sets it, after
building the book) a missing build is a failure.
"""

import json
import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

import buildkit
from sam.book.build.html import CDN_RE
from sam.book.build.plan import chapter_names
from sam.book.build.typography import units_glued
from sam.book.catalogue import REPO_ROOT, load_catalogue

pytestmark = pytest.mark.build

HTML = REPO_ROOT / "_build" / "html"
GENERATED = REPO_ROOT / "book" / "generated"


@pytest.fixture(scope="module")
def html():
    buildkit.require(
        (HTML / "index.html").exists(), f"{HTML / 'index.html'} is missing: the book is not built (make book)"
    )
    return HTML


class _Refs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs = []  # (tag, attr, value)

    def handle_starttag(self, tag, attrs):
        for k, v in attrs:
            if v is not None and (k in ("href", "src") or (tag == "object" and k == "data")):
                self.refs.append((tag, k, v))


def _refs(path: Path):
    p = _Refs()
    p.feed(path.read_text(encoding="utf-8", errors="replace"))
    return p.refs


def _is_external(v: str) -> bool:
    """A reference the browser fetches from elsewhere: any scheme but ``data:`` (an image inside the page)."""
    s = urlsplit(v)
    return (bool(s.scheme) and s.scheme != "data") or v.startswith("//")


def _page(name: str) -> Path:
    return HTML / "book" / "generated" / f"{name}.html"


def test_every_catalogue_entry_has_a_page_with_an_image(html):
    for e in load_catalogue():
        page = _page(e.id)
        assert page.exists(), f"no page for catalogue entry {e.id}"
        imgs = [
            v
            for tag, k, v in _refs(page)
            if tag == "img" and k == "src" and not _is_external(v) and not v.startswith("data:")
        ]
        assert imgs, f"page {page.name} has no image"
        for v in imgs:
            assert (page.parent / unquote(urlsplit(v).path)).is_file(), (page.name, v)


def test_the_gallery_shows_every_figure(html):
    page = _page("gallery")
    text = page.read_text(encoding="utf-8")
    imgs = [v for tag, k, v in _refs(page) if tag == "img" and k == "src"]
    assert len(imgs) >= len(load_catalogue())
    for e in load_catalogue():
        assert f'href="{e.id}.html"' in text, e.id
    assert "inferred" in text


def test_every_chapter_has_a_page(html):
    for name in [*chapter_names(), "provenance"]:
        if (REPO_ROOT / "notebooks" / f"{name}.ipynb").exists():
            assert _page(name).exists(), name
    for md in (REPO_ROOT / "book").glob("*.md"):
        assert (HTML / "book" / f"{md.stem}.html").exists(), md.name


def test_no_broken_local_link_or_image(html):
    broken = []
    # _static/*.html are the theme's Jinja macro files, copied verbatim, not pages
    pages = sorted(p for p in html.rglob("*.html") if "_static" not in p.relative_to(html).parts)
    assert len(pages) > len(load_catalogue())
    for page in pages:
        for tag, attr, v in _refs(page):
            if _is_external(v) or v.startswith(("#", "data:", "javascript:", "mailto:")):
                continue
            path = unquote(urlsplit(v).path)
            if not path:
                continue
            target = (page.parent / path).resolve()
            if path.endswith("/"):
                target = target / "index.html"
            if not target.exists():
                broken.append(f"{page.relative_to(html)}: <{tag} {attr}={v!r}>")
    assert not broken, "broken local links/images:\n" + "\n".join(broken[:50])


def test_nothing_is_loaded_from_a_cdn(html):
    """No html/js/css file of the site names a CDN, and no page loads a remote script or style."""
    bad = []
    names = re.compile(r"jsdelivr|unpkg\.com|cdnjs|googleapis|gstatic", re.I)
    for f in sorted(html.rglob("*")):
        if f.suffix not in (".html", ".js", ".css", ".json", ".mjs") or not f.is_file():
            continue
        text = f.read_text(encoding="utf-8", errors="replace")
        for m in list(CDN_RE.finditer(text)) + list(names.finditer(text)):
            bad.append(f"{f.relative_to(html)}: ...{text[max(0, m.start() - 60) : m.end() + 20]}...")
    for page in html.rglob("*.html"):
        for tag, attr, v in _refs(page):
            if tag in ("script", "link", "img", "iframe") and _is_external(v):
                bad.append(f"{page.relative_to(html)}: remote <{tag} {attr}={v!r}>")
    assert not bad, "remote addresses in the site:\n" + "\n".join(bad[:30])


def test_mathjax_and_widgets_are_served_locally(html):
    vendor = html / "_static" / "vendor"
    assert (vendor / "mathjax" / "tex-chtml.js").is_file()
    assert (vendor / "require.min.js").is_file()
    assert (vendor / "html-manager" / "embed-amd.js").is_file()
    methods = (html / "book" / "methods.html").read_text(encoding="utf-8")
    assert "_static/vendor/mathjax/tex-chtml.js" in methods


def test_the_injected_parameters_are_hidden(html):
    e = load_catalogue()[0]
    text = _page(e.id).read_text(encoding="utf-8")
    assert "Parameters" in text and "injected-parameters" not in text
    assert "figure_id: str = " not in text  # the template's default cell is removed too


def test_provenance_lists_every_notebook_and_the_venv_kernel(html):
    prov = json.loads((GENERATED / "provenance.json").read_text())["notebooks"]
    text = _page("provenance").read_text(encoding="utf-8")
    for e in load_catalogue():
        # each executed page is named by its title, a link to it (never by its id: the reader knows the title)
        link = rf'<td>(<p>)?<a class="reference internal" href="{re.escape(e.id)}.html">'
        # as every page sets a quantity (in a table's cell: the unit held to its number, the equals sign free)
        link += rf"<span[^>]*>{re.escape(units_glued(e.title, equals=False))}</span>"
        assert e.id in prov and re.search(link, text), e.id
    assert ".venv/bin/python" in text, "the kernel did not run the venv's python"
    assert re.search(r"git commit.*?[0-9a-f]{40}", text, re.S)


def test_figure_reports_exist_for_every_entry(html):
    for e in load_catalogue():
        rep = json.loads((GENERATED / f"{e.id}.json").read_text())
        assert rep["figure_id"] == e.id
        assert rep["parameters"] == e.parameters()
        assert rep["report"]["status"] in ("completed", "singular", "overflow")


def test_every_page_s_navigation_starts_with_the_landing_page(html):
    """The book's findings (the landing page, ``root`` of ``_toc.yml``) are the first entry of every page's
    navigation, so a reader deep in the book reaches them in one click (the theme leaves the root out unless
    ``home_page_in_toc`` is set, and ``_config.yml``'s theme options replace what Jupyter Book derives)."""
    import yaml
    from bs4 import BeautifulSoup

    root = yaml.safe_load((REPO_ROOT / "_toc.yml").read_text(encoding="utf-8"))["root"]
    landing = (REPO_ROOT / root).with_suffix(".html").name
    pages = [p for p in (html / "book").rglob("*.html")]
    assert len(pages) >= 20
    for p in pages:
        nav = BeautifulSoup(p.read_text(encoding="utf-8"), "html.parser").select_one("nav.bd-links")
        assert nav is not None, p.name
        first = nav.select_one("a")
        target = first["href"].split("#")[0].rsplit("/", 1)[-1] or p.name  # "#": the page itself
        assert target == landing, (p.name, first)
        assert first.get_text(strip=True), p.name


#: A file an executed page shows or links from its output folder: an ``{image}`` or ``{figure}`` directive, a
#: Markdown image or link, a download role.
_LOCAL_FILE_RX = re.compile(
    r"```\{(?:image|figure)\}\s+([^\s`\\]+)|!?\[[^\]\n]*\]\(([^)\s:#]+\.(?:png|svg|csv|json|npz))\)"
    r"|\{download\}`[^`<]*<([^>`]+)>`"
)


def test_every_file_an_executed_page_shows_is_declared_by_the_page_that_writes_it(html):
    """The manifest (``book/chapters.yml``) is the one place that says what each page writes; a page that shows a
    file of the output folder that no page declares (the pulleys and two-mass pages wrote their panels beside them
    undeclared) is built from a file the build cannot hash, order or restore: delete it and the HTML build fails
    while the page counts as current. Read from the executed notebooks, so a new page that writes a file is checked
    without editing this test."""
    from sam.book.build import plan

    declared = {name for job in plan.plan() for name in job.declared()}
    build_own = {"gallery.md", "gallery-images", plan.HASHES, plan.PROVENANCE}  # written by the build, not a page
    undeclared = {}
    for nb in sorted(GENERATED.glob("*.ipynb")):
        text = json.loads(nb.read_text(encoding="utf-8"))
        body = json.dumps([c.get("outputs", []) for c in text["cells"]] + [c["source"] for c in text["cells"]])
        body = body.encode().decode("unicode_escape", errors="ignore")
        for m in _LOCAL_FILE_RX.finditer(body):
            name = next(g for g in m.groups() if g)
            if "/" in name or name.startswith(".."):
                continue  # a page of the book, not a file of the output folder
            if (GENERATED / name).exists() and name not in declared and name.split("/")[0] not in build_own:
                undeclared.setdefault(nb.name, []).append(name)
    assert undeclared == {}, undeclared


def test_the_declared_file_check_finds_an_image_a_link_and_a_download():
    found = [
        next(g for g in m.groups() if g)
        for m in _LOCAL_FILE_RX.finditer(
            "```{image} pulleys-r_fig-0.png\n:alt: x\n``` ![a](b.png) [the table](periodic_orbits.csv) "
            "{download}`CSV <periodic_orbits.csv>` [a page](ledger.ipynb) [out](https://x.org/a.png)"
        )
    ]
    assert found == ["pulleys-r_fig-0.png", "b.png", "periodic_orbits.csv", "periodic_orbits.csv"]
