"""``make pdf``: the PDF of the report (sam.book.pdf), opened and read back with pypdf.

Builds the PDF from the executed book into a temporary file (single-page HTML,
printed by headless chromium) and checks: one page or more per chapter (each
chapter starts a page), the text of every page title of the table of
contents, every claim of the ledger with its verdict and the verdicts'
meanings, and as many images as the single-page HTML shows.
"""
from __future__ import annotations

import json
import re
import unicodedata

import pytest

import browserkit as bk
from sam.book import pdf as P
from sam.book.catalogue import REPO_ROOT

pytestmark = [pytest.mark.build, pytest.mark.browser, pytest.mark.slow]

pypdf = pytest.importorskip("pypdf")


def _norm(s: str) -> str:
    s = unicodedata.normalize("NFKC", s).replace("\u2019", "'").replace("\u2018", "'")
    s = s.replace("\u201c", '"').replace("\u201d", '"').replace("\u2014", "-").replace("\u2013", "-")
    return " ".join(s.split())


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    bk.require_file(REPO_ROOT / "_build" / "html" / "index.html")
    bk.require_browser()
    out = tmp_path_factory.mktemp("pdf") / "sam-report.pdf"
    state = P.build_pdf(out=out, log=lambda *a: None)
    reader = pypdf.PdfReader(str(out))
    text = _norm(" ".join(page.extract_text() or "" for page in reader.pages))
    return out, state, reader, text


def test_pdf_has_a_page_per_chapter_and_every_title(report):
    out, state, reader, text = report
    titles = P.toc_titles()
    assert len(reader.pages) >= len(titles), (len(reader.pages), len(titles))
    missing = [t for t in titles if _norm(t) not in text]
    assert not missing, f"titles not in the PDF's text: {missing}"
    assert state["bytes"] == out.stat().st_size and out.read_bytes().startswith(b"%PDF-")


def test_pdf_has_the_images_and_the_mathematics(report):
    out, state, reader, text = report
    html = next(P.SINGLE_HTML.rglob("sam-report.html")).read_text(encoding="utf-8")
    n_img = len(re.findall(r"<img\b", html))
    assert state["images"] >= n_img > 10
    n_pdf = sum(len(page.images) for page in reader.pages)
    assert n_pdf >= n_img, (n_pdf, n_img)
    assert state["math"] > 50 and state["mathErrors"] == 0


def test_pdf_has_the_ledger_verdicts(report):
    out, state, reader, text = report
    path = REPO_ROOT / "book" / "generated" / "ledger.json"
    bk.require_file(path)
    from sam.book.ledgerpage import VERDICT_MEANING

    ledger = json.loads(path.read_text(encoding="utf-8"))
    for verdict, meaning in VERDICT_MEANING.items():
        assert _norm(meaning) in text, verdict
    # each claim's entry opens with "<id>: <verdict>"; compared without white space, since a line
    # may break anywhere in print (the summary table's narrow column even splits ids across pages)
    flat = re.sub(r"\s+", "", text)
    for claim in ledger["claims"]:
        assert re.sub(r"\s+", "", f"{claim['id']}:{claim['verdict']}") in flat, claim["id"]
