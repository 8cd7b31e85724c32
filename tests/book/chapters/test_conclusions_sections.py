"""The conclusions' claim sections (sam.book.chapters.conclusions.claim_sections): each claim in exactly one
section, chosen by its verdict; named by its title, never its id; a summary never quoted; nothing cut short."""

from __future__ import annotations

import re

from sam.book.chapters import conclusions as CC
from sam.book.ledger.rules import PARTLY, REFUTED, REFUTED_TESTABLE, REPRODUCED, REPRODUCED_TESTABLE, UNTESTABLE


def _part(verdict, statement="s", cases=(), counterexample="", reason=""):
    return {
        "statement": statement,
        "verdict": verdict,
        "cases": list(cases),
        "counterexample": counterexample,
        "reason": reason,
    }


def _claim(cid, verdict, parts, wording="quotation", text=None, source="seed", other=None):
    readings = [{"verdict": verdict, "parts": parts}]
    if other:
        readings.append({"verdict": other, "parts": [_part(other)]})
    return {
        "id": cid,
        "source": source,
        "verdict": verdict,
        "wording": wording,
        "claim": text or f"What {cid[:4]} says.",
        "readings": readings,
    }


_CASE = {"name": "μ = 21", "ok": True, "detail": "r_max = 1.02 r0", "evidence": "wiki-mu21"}
_LONG = "First sentence of a long quotation, which goes on for a while. " * 6 + "The last images end here."
LEDGER = {
    "sources": {},
    "claims": [
        _claim("paper-equations", REPRODUCED, [_part(REPRODUCED, cases=[_CASE])], other=PARTLY),
        _claim(
            "paper-radius", REFUTED, [_part(REFUTED, counterexample="; ".join(f"case {k} fails" for k in range(40)))]
        ),
        _claim(
            "paper-first-set",
            PARTLY,
            [_part(REPRODUCED, "one", [_CASE]), _part(REFUTED, "two", counterexample="x")],
        ),
        _claim(
            "paper-wikipedia-accurate",
            REPRODUCED_TESTABLE,
            [
                _part(REPRODUCED, "paper-equations: What paper-equations says"),
                _part(UNTESTABLE, "paper-images: What paper-images says"),
            ],
            text=_LONG,
        ),
        _claim(
            "paper-images",
            UNTESTABLE,
            [_part(UNTESTABLE, cases=[_CASE, {**_CASE, "name": "μ = 24"}], reason="shown for context: the cases")],
        ),
        _claim(
            "paper-latter-singular",
            REFUTED_TESTABLE,
            [_part(REFUTED, counterexample="paper-first-set: partly")],
        ),
        _claim("wiki-4", PARTLY, [_part(PARTLY, reason="r")], wording="summary", source="wikipedia"),
    ],
}


def _items(section: str) -> list:
    return re.findall(r"^- \*\*\{ref\}`[^`]*<([^>]+)>`\*\*", section, flags=re.MULTILINE)


def test_every_claim_in_exactly_one_section_chosen_by_its_verdict():
    for source in ("seed", "wikipedia"):
        sections = dict(zip(("right", "wrong", "undecided"), CC.claim_sections(LEDGER, source), strict=True))
        placed = [(cid, name) for name, text in sections.items() for cid in _items(text)]
        claims = [c for c in LEDGER["claims"] if c["source"] == source]
        assert sorted(placed) == sorted((c["id"], CC.SECTION_OF[c["verdict"]]) for c in claims)


def test_no_claim_id_outside_a_link_target():
    text = "\n".join(CC.claim_sections(LEDGER, "seed") + CC.claim_sections(LEDGER, "wikipedia"))
    bare = re.sub(r"<[^>]*>", "", text)
    assert [c["id"] for c in LEDGER["claims"] if re.search(rf"(?<![\w-]){c['id']}(?![\w-])", bare)] == []
    assert CC.named_claims("paper-first-set: partly", LEDGER).startswith("{ref}`the first images")


def test_only_a_quotation_is_quoted():
    right, wrong, _ = CC.claim_sections(LEDGER, "wikipedia")
    assert "\u201c" not in wrong and "as the project summarises it: What wiki says." in wrong
    assert "\u201cWhat pape says.\u201d" in CC.claim_sections(LEDGER, "seed")[0]


def test_nothing_is_cut_short():
    right, wrong, undecided = CC.claim_sections(LEDGER, "seed")
    assert all(f"case {k} fails" in wrong for k in range(40))  # a list of failing cases is whole
    assert "μ = 21: r_max = 1.02 r0; μ = 24: r_max = 1.02 r0." in undecided  # what is shown for context follows
    quote = re.search(r"\u201c(First sentence[^\u201d]*)\u201d", right).group(1)
    assert quote.endswith("while.") and "\u2026" not in quote and "..." not in quote
    assert CC.whole_sentences("A. B c d.", 3) == "A." and CC.whole_sentences("No full stop at all", 5) == (
        "No full stop at all"
    )
    assert "under reading 2 of the ledger: *partly*." in right
