"""The catalogue is validated against its declared schema (sam/book/figures.schema.json) before any work (issue
13, items 1, 4).

Every bad catalogue: ``python -m sam book build`` exits 2 with one line naming the file, the figure id
(or ``defaults``), the key and the allowed values; no notebook is written anywhere.
"""

import json

import pytest
import yaml

from doors_helpers import assert_refused, run_main, tree
from sam.book.build import plan
from sam.book.catalogue import CATALOGUE_PATH, SCHEMA_PATH, CatalogueError, load_catalogue

HEAD = """defaults: {r0: 1.0, rdot0: 0.0, thetadot0: 0.0, t_max: 1.0, dt: 0.001, threshold: 0.01, g: 9.8}
groups:
  g1: {title: T, source: S}
figures:
"""
GOOD = "  - {id: ok-mu2, group: g1, title: x, mu: 2.0, theta0: 90.0}\n"


def fig(**kw) -> str:
    d = {"id": "a", "group": "g1", "title": "x", "mu": 2.0, "theta0": 90.0}
    for k, v in kw.items():
        if v is None:
            d.pop(k)
        else:
            d[k] = v
    return "  - " + yaml.safe_dump(d, default_flow_style=True, sort_keys=False).strip() + "\n"


CASES = [
    # name, text, the pieces the one-line message must contain
    ("missing mu", HEAD + fig(mu=None), ["figure 'a'", "'mu'", "a number > 0"]),
    ("missing title", HEAD + fig(title=None), ["figure 'a'", "'title'", "a non-empty text"]),
    ("mu list", HEAD + fig(mu=[1, 2]), ["figure 'a'", "mu: got [1, 2]", "a number > 0"]),
    ("mu abc", HEAD + fig(mu="abc"), ["figure 'a'", "mu: got 'abc'", "a number > 0"]),
    ("mu true", HEAD + fig(mu=True), ["figure 'a'", "mu: got True (a boolean)", "a number > 0"]),
    ("mu '2.5'", HEAD + fig(mu="2.5"), ["figure 'a'", "mu: got '2.5' (a string)", "a number > 0"]),
    ("mu 0", HEAD + fig(mu=0), ["figure 'a'", "mu: got 0", "a number > 0"]),
    ("empty file", "", ["is empty", "groups", "figures"]),
    ("only a comment", "# nothing\n", ["is empty"]),
    ("no groups", "figures:\n" + fig(), ["missing key 'groups'"]),
    ("no figures", HEAD.replace("figures:\n", ""), ["missing key 'figures'"]),
    ("empty figures", HEAD.replace("figures:\n", "figures: []\n"), ["figures: empty"]),
    ("yaml syntax", HEAD + "  - {id: a, group: g1, title: x, mu: 2, theta0: 90\n", ["YAML syntax error", ":6:"]),
    ("yaml tab", HEAD + "\t- {id: a}\n", ["YAML syntax error", ":5:1:"]),
    ("typo in defaults", HEAD.replace("t_max", "tmax") + fig(), ["defaults: unknown key 'tmax'", "t_max"]),
    ("typo in a figure", HEAD + fig(tmax=3.0), ["figure 'a'", "unknown key 'tmax'", "t_max"]),
    ("bad default value", HEAD.replace("dt: 0.001", "dt: fast") + fig(), ["defaults: dt: got 'fast'", "a number > 0"]),
    ("top-level typo", "figure:\n" + HEAD, ["unknown key 'figure'"]),
    ("not a mapping", "- 1\n- 2\n", ["got a list", "a mapping"]),
    ("duplicate id", HEAD + fig() + fig(), ["figure 'a' (figures[1])", "duplicate id"]),
    ("unknown group", HEAD + fig(group="g2"), ["figure 'a'", "group: got 'g2'", "g1"]),
    ("dt >= t_max", HEAD + fig(dt=2.0), ["figure 'a'", "dt must be < t_max"]),
    ("theta0 inf", HEAD + fig(theta0=float("inf")), ["figure 'a'", "theta0 must be finite"]),
    ("id escapes", HEAD + fig(id="../../evil"), ["figure '../../evil'", "id: got '../../evil'", "letters, digits"]),
    ("id into the templates", HEAD + fig(id="../../notebooks/trajectory"), ["id: got '../../notebooks/trajectory'"]),
    ("id absolute", HEAD + fig(id="/tmp/evil"), ["id: got '/tmp/evil'"]),
    ("id hidden", HEAD + fig(id=".hashes"), ["id: got '.hashes'"]),
    ("id empty", HEAD + fig(id=""), ["id: got ''"]),
    ("id newline", HEAD + fig(id="x\n"), ["id: got 'x\\n'"]),
    ("id number", HEAD + fig(id=12), ["id: got 12 (an integer)"]),
    (
        "group title missing",
        HEAD.replace("{title: T, source: S}", "{source: S}") + fig(),
        ["group 'g1'", "missing key 'title'"],
    ),
]


@pytest.mark.parametrize("name, text, needles", CASES, ids=[c[0] for c in CASES])
def test_load_catalogue_refuses_with_one_line(tmp_path, name, text, needles):
    path = tmp_path / "cat.yml"
    path.write_text(text)
    with pytest.raises(CatalogueError) as info:
        load_catalogue(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(str(path)) or "cat.yml" in msg.split(":")[0]
    for n in needles:
        assert n in msg, (n, msg)


@pytest.mark.parametrize(
    "name, text, needles",
    [
        c
        for c in CASES
        if c[0]
        in (
            "mu true",
            "mu '2.5'",
            "yaml syntax",
            "typo in defaults",
            "empty file",
            "id escapes",
            "id into the templates",
        )
    ],
    ids=lambda c: c if isinstance(c, str) else "",
)
def test_bookbuild_refuses_before_any_notebook_runs(tmp_path, name, text, needles):
    cat = tmp_path / "cat.yml"
    cat.write_text(text)
    outdir = tmp_path / "a" / "b"
    before = tree(tmp_path)
    argv = ["book", "build", "--catalogue", str(cat), "--outdir", str(outdir), "--no-html", "--no-chapters"]
    proc = run_main("-m", "sam", *argv, cwd=tmp_path)  # in this process: the message and the status
    assert_refused(proc, "cat.yml", *needles)
    assert tree(tmp_path) == before  # nothing written, in particular no ../../evil.ipynb


def test_the_committed_catalogue_passes_its_schema():
    import jsonschema

    data = yaml.safe_load(CATALOGUE_PATH.read_text())
    jsonschema.Draft202012Validator(json.loads(SCHEMA_PATH.read_text())).validate(data)
    assert len(load_catalogue()) == len(data["figures"])


def test_the_schema_is_a_valid_json_schema():
    import jsonschema

    jsonschema.Draft202012Validator.check_schema(json.loads(SCHEMA_PATH.read_text()))


def test_booleans_and_strings_never_reach_the_run(tmp_path):
    """mu: true ran as mu = 1.0 and mu: "2.5" was accepted before the schema."""
    for bad in ("true", '"2.5"', "yes", "null"):
        path = tmp_path / "cat.yml"
        path.write_text(HEAD + f"  - {{id: a, group: g1, title: x, mu: {bad}, theta0: 90.0}}\n")
        with pytest.raises(CatalogueError, match="mu: got"):
            load_catalogue(path)


# -- output paths of the build (item 1) ------------------------------------------------
@pytest.mark.parametrize("name", ["../../evil", "../x", "a/b", "/abs", ".hidden", "", "a" * 101, "x\n"])
def test_output_path_refuses_names_that_escape(tmp_path, name):
    with pytest.raises(ValueError, match="not allowed|outside"):
        plan.output_path(tmp_path / "gen", name)


def test_output_path_accepts_catalogue_ids(tmp_path):
    for e in load_catalogue():
        assert plan.output_path(tmp_path, e.id).parent == tmp_path


def test_plan_refuses_an_id_that_is_a_chapter(tmp_path):
    cat = tmp_path / "cat.yml"
    cat.write_text(HEAD + fig(id="ledger"))
    with pytest.raises(ValueError, match="'ledger' is reserved"):
        plan.plan(cat, tmp_path / "gen")
