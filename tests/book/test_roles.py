"""Claims meet figures through declared roles: the catalogue's ``roles:``, the claims' selectors, computed counts."""

import re
from types import SimpleNamespace

import pytest
import yaml

from sam.book import catalogue as CAT
from sam.book.chapters import paper_code as PC
from sam.book.ledger import claims as L
from sam.book.ledger import paperchecks as LC
from sam.book.ledger import rules as LR


def _catalogue(tmp_path, change):
    data = yaml.safe_load(CAT.CATALOGUE_PATH.read_text(encoding="utf-8"))
    change(data)
    p = tmp_path / "figures.yml"
    p.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
    return p


def _extra_paper_own(data):
    last = max(f["paper"]["position"] for f in data["figures"] if "paper" in f)
    data["figures"].append(
        {
            "id": "paper-mu7",
            "group": "paper-own",
            "roles": ["paper-own"],
            "title": "mu = 7",
            "mu": 7.0,
            "theta0": -90.0,
            "paper": {"position": last + 1, "caption": "SAM for mu = 7"},
        }
    )


def test_every_catalogue_role_is_declared_and_every_figure_plays_one():
    entries = CAT.load_catalogue()
    assert CAT.ROLES and all(e.roles and set(e.roles) <= set(CAT.ROLES) for e in entries)
    assert set(CAT.PAPER_ROLES) <= set(CAT.ROLES)


def test_an_unknown_role_is_refused_in_one_line_naming_the_figure_and_the_allowed_roles(tmp_path):
    def bad(data):
        data["figures"][2]["roles"] = ["paper-comparison", "paper-owm"]

    p = _catalogue(tmp_path, bad)
    with pytest.raises(CAT.CatalogueError) as err:
        CAT.load_catalogue(p)
    msg = str(err.value)
    assert "\n" not in msg and "'wiki-mu1.667'" in msg and "'paper-owm'" in msg
    assert all(r in msg for r in CAT.ROLES), msg
    with pytest.raises(ValueError, match="allowed: one or more of paper-comparison"):
        CAT.with_role(CAT.load_catalogue(), "paper-owm")


def test_an_unknown_role_in_a_claims_selector_is_refused_in_one_line(tmp_path):
    data = L.load_claims()
    data["claims"][0]["figures"] = {"states": {"role": "gallery"}}
    p = tmp_path / "claims.yml"
    p.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
    with pytest.raises(ValueError) as err:
        L.load_claims(p)
    msg = str(err.value)
    assert "\n" not in msg and "claim 'wiki-1'" in msg and "figures.states.role" in msg and "'gallery'" in msg
    assert "mechanics-sample" in msg


def test_a_claims_key_the_schema_does_not_declare_is_refused(tmp_path):
    data = L.load_claims()
    data["claims"][3]["figure"] = {"set": {"role": "paper-own"}}
    p = tmp_path / "claims.yml"
    p.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
    with pytest.raises(ValueError, match=r"claim 'wiki-4' \(claims\[3\]\): the entry: unknown key 'figure'"):
        L.load_claims(p)


def test_a_figure_added_with_role_paper_own_changes_the_computed_count(tmp_path, monkeypatch):
    base = CAT.load_catalogue()
    more = CAT.load_catalogue(_catalogue(tmp_path, _extra_paper_own))
    n = len(CAT.paper_figures(base))
    assert len(CAT.paper_figures(more)) == n + 1 and len(PC.paper_entries(tmp_path / "figures.yml")) == n + 1
    assert CAT.count_words(n) == "twelve" and CAT.count_words(n + 1) == "thirteen"

    # the ledger's sentence of paper-types counts the figures its selector picks (no simulation: parts stubbed)
    part = LR.existential("singular motion occurs", "c", [LR.Case("x", True, "d")])
    monkeypatch.setattr(LC, "types_parts", lambda ctx, es, kinds, question=None: [part])
    spec = next(c for c in L.load_claims()["claims"] if c["check"] == "paper_types")
    words = [LC.check_paper_types(LR.LedgerContext(entries=es), spec).check for es in (base, more)]
    assert "the paper's twelve figures" in words[0] and "the paper's thirteen figures" in words[1]
    # the last figure of the paper is found by its place, not its id
    last = next(c for c in L.load_claims()["claims"] if c["check"] == "last_unbounded")
    assert LR.LedgerContext(entries=more).figure(last, "set").id == "paper-mu7"
    assert LR.LedgerContext(entries=base).figure(last, "set").id == "paper-mu0.9"


def _claim(cid, source):
    return SimpleNamespace(id=cid, source=source, verdict=LR.REPRODUCED, claim=f"the claim {cid}", readings=())


def test_a_claim_named_wiki_11_of_another_source_does_not_enter_paper_wikipedia_accurate():
    spec = next(c for c in L.load_claims()["claims"] if c["check"] == "wikipedia_accurate")
    done = {
        c.id: c
        for c in (
            _claim("wiki-1", "wikipedia"),
            _claim("paper-equations", "seed"),
            _claim("paper-types", "seed"),
            _claim("paper-images", "seed"),
            _claim("wiki-11", "seed"),
            _claim("an-article-claim", "wikipedia"),
        )
    }
    out = LC.check_wikipedia_accurate(SimpleNamespace(done=done, titles={}), spec)
    own, article = out.readings

    def named(parts):  # each part names its claim by a link to the claim's entry: {ref}`title <id>`
        return [re.fullmatch(r"\{ref\}`[^<]*<([^>]+)>`", p.statement).group(1) for p in parts]

    assert named(own) == ["paper-equations", "paper-types", "paper-images"]
    # by its declared source, not its id: wiki-11 (seed) is out, a Wikipedia claim of any name is in
    assert named(article) == ["wiki-1", "an-article-claim"]
    assert out.measured["n_reproduced"] == 2


def test_no_claim_check_selects_figures_by_id_group_or_prefix():
    import inspect

    src = "".join(inspect.getsource(m) for m in (L, LC, LR))
    for needle in (
        'startswith("wiki',
        ".group(",
        "e.group",
        'entry("',
        "wikipedia-comparison",
        '"paper-mu',
        '"gallery-mu',
        '"pivot-mu',
    ):
        assert needle not in src, needle


def _imports(path):
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = set()
    for node in ast.walk(tree):  # lazy imports inside functions count too
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
            out.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def _path(module: str):
    """The file of a module of the package, from its dotted name."""
    return CAT.REPO_ROOT.joinpath(*module.split(".")).with_suffix(".py")


def test_the_ledger_reads_chapters_data_and_no_chapter_it_reads_imports_it_back():
    ledger_modules = {
        f"sam.book.ledger.{p.stem}"
        for p in (CAT.REPO_ROOT / "sam" / "book" / "ledger").glob("*.py")
        if p.stem != "__init__"
    }
    assert {"sam.book.ledger.claims", "sam.book.ledger.rules", "sam.book.ledger.checks"} <= ledger_modules
    read = set()
    for m in ledger_modules:
        read |= {
            i for i in _imports(_path(m)) if i.startswith("sam.book.") and i not in ledger_modules and _path(i).exists()
        }
    assert {"sam.book.chapters.poincare", "sam.book.chapters.collisions"} <= read
    for m in read:
        back = _imports(_path(m)) & ledger_modules
        assert not back, f"{m} imports {back}"
    # the checks do not import the front, the rules import neither
    for m in ledger_modules - {"sam.book.ledger.claims"}:
        assert not _imports(_path(m)) & {"sam.book.ledger.claims"}, m
    assert not _imports(_path("sam.book.ledger.rules")) & (ledger_modules - {"sam.book.ledger.rules"})
    for m in ledger_modules:
        assert len(_path(m).read_text(encoding="utf-8").splitlines()) < 700, m
