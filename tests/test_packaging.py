"""pyproject.toml declares what the package and its tests need, and requirements.txt pins it exactly.

Installing ``sam`` with its ``[project] dependencies`` must bring every distribution the command line
(``python -m sam`` and the modules it imports, lazily or not) imports; the extras must bring every
distribution the tests import; a data file the package reads next to its modules must be package data.
"""
import ast
import fnmatch
import importlib.metadata as md
import re
import sys
import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

REPO = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
#: The command line's modules: sam.cli (which imports every sub-command's library module) and the package itself.
CLI_ROOTS = ("cli", "__init__")


def _module_path(mod: str) -> Path | None:
    """The file of the sam module ``mod`` (dotted below ``sam``: ``"cli"``, ``"sweeps"``, ``"sweeps.grid"``)."""
    base = REPO / "sam" / Path(*mod.split("."))
    for cand in (base.with_suffix(".py"), base / "__init__.py"):
        if cand.exists():
            return cand
    return None


def _imports(path: Path, mod: str = ""):
    """(third-party top-level names, sam modules) imported anywhere in ``path`` (lazy imports too).

    ``mod`` is the module's dotted name below ``sam`` (to resolve relative imports); the sam
    modules are returned by the same kind of name, and a package brings its submodules.
    """
    third, internal = set(), set()
    package = mod.split(".")[:-1] if path.name != "__init__.py" else (mod.split(".") if mod != "__init__" else [])
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [a.name.split(".") for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level or (node.module or "").split(".")[0] == "sam":
                if node.level:
                    base = package[:len(package) - (node.level - 1)] if node.level > 1 else list(package)
                else:
                    base = []
                parts = base + [x for x in (node.module or "").split(".")[0 if node.level else 1:] if x]
                if node.module is None or (not node.level and len(parts) == 0):
                    internal |= {".".join(base + [a.name]) for a in node.names}
                else:
                    internal.add(".".join(parts))
                    internal |= {".".join(parts + [a.name]) for a in node.names}
                continue
            names = [node.module.split(".")]
        else:
            continue
        for parts in names:
            if parts[0] == "sam":
                internal.add(".".join(parts[1:]) if len(parts) > 1 else "__init__")
            elif parts[0] not in sys.stdlib_module_names:
                third.add(parts[0])
    found = {m for m in internal if _module_path(m) is not None}
    if path.name == "__init__.py" and mod != "__init__":  # a package brings its submodules
        found |= {f"{mod}.{q.stem}" for q in path.parent.glob("*.py") if q.name != "__init__.py"}
    return third, found


def _distributions(modules) -> set:
    owners = md.packages_distributions()
    out = set()
    for m in modules:
        assert m in owners, f"no installed distribution provides the module {m!r}"
        out |= {canonicalize_name(d) for d in owners[m]}
    return out


def _closure(requirements) -> set:
    """The distributions ``pip install`` of ``requirements`` brings (their install requirements, recursively)."""
    seen, todo = set(), [canonicalize_name(Requirement(r).name) for r in requirements]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for req in md.requires(name) or []:
            r = Requirement(req)
            if r.marker is None or r.marker.evaluate({"extra": ""}):
                todo.append(canonicalize_name(r.name))
    return seen


def _core():
    return PYPROJECT["project"]["dependencies"]


def _extras():
    return [r for reqs in PYPROJECT["project"]["optional-dependencies"].values() for r in reqs]


def test_the_command_lines_imports_come_with_the_core_dependencies():
    seen, todo, third = set(), list(CLI_ROOTS), set()
    while todo:
        mod = todo.pop()
        if mod in seen:
            continue
        seen.add(mod)
        t, internal = _imports(_module_path(mod), mod)
        third |= t
        todo += sorted(internal)
    assert "figures" in seen and "csvfile" in seen  # the walk follows lazy imports (cli.report_run imports figures)
    assert {"sweeps", "pulleys", "twoswing", "classify", "periodic"} <= seen  # every sub-command's module
    missing = _distributions(third) - _closure(_core())
    assert not missing, f"imported by python -m sam but not brought by [project] dependencies: {sorted(missing)}"


def test_the_tests_imports_come_with_the_extras():
    third = set()
    for path in (REPO / "tests").glob("*.py"):
        third |= _imports(path)[0]
    third -= {p.stem for p in (REPO / "tests").glob("*.py")}  # the tests' own helper modules
    missing = _distributions(third) - _closure(_core() + _extras())
    assert not missing, f"imported by the tests but not brought by the dependencies and extras: {sorted(missing)}"


def test_data_files_next_to_the_modules_are_package_data():
    globs = PYPROJECT["tool"]["setuptools"].get("package-data", {}).get("sam", [])
    data = sorted(p.name for p in (REPO / "sam").iterdir() if p.is_file() and p.suffix not in (".py", ".pyc"))
    assert "figures.schema.json" in data
    missing = [name for name in data if not any(fnmatch.fnmatch(name, g) for g in globs)]
    assert not missing, f"not in [tool.setuptools.package-data] sam: {missing}"


def test_every_direct_dependency_is_pinned_exactly():
    pins = {}
    for line in (REPO / "requirements.txt").read_text(encoding="utf-8").splitlines():
        m = re.fullmatch(r"([A-Za-z0-9_.\-]+)==(\S+)", line.strip())
        if m:
            pins[canonicalize_name(m.group(1))] = m.group(2)
    for req in _core() + _extras():
        name = canonicalize_name(Requirement(req).name)
        assert name in pins, f"{name} is not pinned as name==version in requirements.txt"
    assert pins["pandas"] and pins["jsonschema"]


def test_import_sam_is_light_and_its_lazy_names_resolve():
    """``import sam`` loads the parameters only; numba, scipy and matplotlib come with the first use."""
    import subprocess

    code = ("import sys, sam\n"
            "heavy = sorted(m for m in ('numba', 'scipy', 'matplotlib', 'sam.integrate', 'sam.sweeps') if m in sys.modules)\n"
            "print(heavy)\n"
            "import numba, sam._jit\n"
            "print(numba.config.CACHE_DIR == sam._jit.CACHE_DIR)\n"
            "from sam.integrate import simulate\n"
            "from sam.sweeps import sweep\n"
            "print(sam.simulate is simulate, sam.sweep is sweep, set(sam.__all__) <= set(dir(sam)))\n")
    env = {**__import__("os").environ, "PYTHONPATH": str(REPO)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    assert out.splitlines() == ["[]", "True", "True True True"], out


#: The package's layers (README, "Architecture: the layers"), lowest first. A module may import its
#: own layer and the ones below; a new module must be placed here. ``sam/__init__`` is the facade
#: (``sam.simulate``, ``sam.sweep``): it may reach the analyses, never the book.
LAYERS = {
    "core": ("_jit", "runspec", "params", "model", "rk4", "models", "integrate", "trajectory", "pulleys",
             "twoswing", "figures", "atomicio", "csvfile", "argparsing"),
    "analysis": ("__init__", "diagnostics", "classify", "periodic", "collision", "decidable", "sweeps", "cluster", "symbolic",
                 "symbolic_extensions", "paper"),
    "book": ("bookbuild", "catalogue", "drift", "artifacts", "report", "ledger", "ledgerpage", "analysischapter",
             "atlaschapter", "periodicchapter", "pulleyreport", "diagfigures", "periodicfigures",
             "orbitbrowser", "explorer", "pdf", "citation"),
    "cli": ("cli", "__main__"),
}


def _layer_of(mod: str) -> int:
    """The rank of the layer of ``mod`` (dotted below ``sam``); a subpackage's module may be placed itself."""
    ranks = {m: i for i, names in enumerate(LAYERS.values()) for m in names}
    return ranks[mod] if mod in ranks else ranks[mod.split(".")[0]]


def test_every_module_is_in_a_layer_and_imports_none_above_it():
    mods = []
    for path in sorted((REPO / "sam").rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        rel = path.relative_to(REPO / "sam").with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" and len(rel.parts) > 1 else rel.parts
        mods.append((".".join(parts), path))
    known = {m for names in LAYERS.values() for m in names}
    unplaced = [m for m, _ in mods if m not in known and m.split(".")[0] not in known]
    assert not unplaced, f"modules in no layer of LAYERS: {unplaced}"
    upward = []
    for mod, path in mods:
        _, imported = _imports(path, mod)
        if mod == "__init__":  # the package's lazy names (PEP 562) are imports too
            import sam

            imported = set(imported) | set(sam._LAZY.values())
        for other in imported:
            if other.split(".")[0] == mod.split(".")[0] and "." in mod:
                continue  # a subpackage's own modules
            if _layer_of(other) > _layer_of(mod):
                upward.append(f"{mod} imports {other}")
    assert not upward, "imports of a higher layer: " + "; ".join(sorted(upward))
