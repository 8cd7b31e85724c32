"""Build the book: execute the notebooks with papermill, then the HTML.

``python -m sam book build`` (what ``make book`` runs) does, in order:

1. **Figure notebooks.** Every entry of the catalogue (``book/figures.yml``,
   :func:`sam.book.catalogue.load_catalogue`) is executed from the template
   ``notebooks/trajectory.ipynb`` into ``<outdir>/<id>.ipynb`` with the
   entry's :meth:`~sam.book.catalogue.FigureEntry.parameters` (plus
   ``outdir="."``), two at a time, in wave :data:`FIGURE_WAVE`.
2. **Chapter notebooks.** Every other ``notebooks/<name>.ipynb`` (not the
   template, not in :data:`EXCLUDE`) into ``<outdir>/<name>.ipynb``. The
   first-wave chapters (the robustness studies among them) run first, longest
   first (:func:`schedule`); each later wave (:data:`CHAPTER_WAVES`, the
   figures' :data:`FIGURE_WAVE`) starts only when every notebook of the
   earlier waves has finished, so it may read what those wrote: the analysis
   chapter and the ledger, then the figure pages, then the conclusions.
   ``provenance`` runs last, alone, because it reports the others.
3. **Pages generated from the catalogue:** ``<outdir>/gallery.md`` and the
   root ``_toc.yml`` (rewritten only when it changed; a test checks the
   committed one).
4. **Offline JavaScript:** MathJax 3, require.js and the ipywidgets HTML
   manager are copied from ``node_modules`` (``npm ci``, pinned in
   ``package.json``/``package-lock.json``) into ``book/_static/vendor/``,
   with the CDN fall-back addresses inside them replaced by local ones.
5. **HTML:** ``jupyter-book build . -W --keep-going`` from a clean
   ``_build`` (any Sphinx warning fails the build).

Every notebook runs with the working directory ``<outdir>`` and the
environment variables ``SAM_BOOK_OUTDIR`` (absolute ``<outdir>``) and
``SAM_CATALOGUE`` (absolute catalogue path), in the venv's ``python3``
kernel. The figure template writes ``<id>.json`` (:func:`sam.book.chapters.trajectory.write_report`),
``<id>.npz`` and ``<id>.drift.png`` (:func:`sam.book.gate.artifacts.write_artifacts`)
next to the executed notebook.

**Incremental.** A notebook is skipped when the record of its last
*successful* execution in ``<outdir>/.hashes.json`` (``{name: {"input": hash,
"outputs": {file: sha256}}}``) has the hash of its inputs and every output it
declares (:meth:`Job.declared`: for a figure ``<id>.ipynb``, ``<id>.json``,
``<id>.npz``, ``<id>.drift.png``; for a chapter its notebook and
:data:`CHAPTER_WRITES`) is as that execution left it (same sha256, or still
absent): a deleted or edited output re-executes its notebook. The inputs are:
the sources of the package's modules its code cells import, recursively (its
import closure, :func:`code_inputs`; every ``sam/**/*.py`` when an import
cannot be resolved) and ``requirements.txt``; for a figure, its
parameters and the template; for a chapter, its notebook, the catalogue, the
repository files it reads (:data:`REPO_INPUTS`: ``book/claims.yml`` for the
ledger), for later waves the notebooks of earlier waves, and the *content* of
the files it reads from ``<outdir>`` (:data:`CHAPTER_READS`: the JSON of
earlier chapters and the figure reports), hashed when its wave starts
(:func:`with_reads`); for ``provenance``, also ``provenance.json`` and the git
commit. A figure id may not take a name a chapter writes
(:data:`sam.book.catalogue.RESERVED_IDS`). The HTML step is skipped when none
of its inputs (the executed notebooks, ``book/**/*.md``, ``book/chapters.yml``,
``_config.yml``, ``_toc.yml``, the static files, ``package-lock.json``,
``requirements.txt``, this module) changed since the last successful HTML
build (hash stored in ``_build/.sam-html-inputs``); otherwise it rebuilds from
a clean ``_build``.

**Failure.** A failing notebook stops the build (no new notebook starts; the
running ones finish and are recorded) with the notebook's name, the failing
cell and its error (``ename: evalue``), and exit status 1. Bad options exit
with status 2.

**Provenance.** Each successful execution is recorded in
``<outdir>/provenance.json``: ``{"notebooks": {name: {"kind", "template",
"seconds", "executed_at", "input_hash"}}}``.

Options::

    --only ID [--only ID ...]  execute only these notebooks (figure ids or
                               chapter names); implies --no-html
    --catalogue PATH           another catalogue (default book/figures.yml)
    --outdir DIR               where executed notebooks go (default
                               book/generated); other than the default
                               implies --no-html; not in notebooks/, sam/,
                               tests/ (the baselines) or the repository's root
    --no-html                  stop after executing the notebooks
    --no-chapters              execute the figure notebooks only
    --jobs N                   notebooks executed in parallel (default 2)
    --force                    ignore the stored hashes: execute every notebook
                               and rebuild the HTML
    --rebuild-html             rebuild the HTML (from a clean _build) even when
                               none of its inputs changed
    --write-toc                only write _toc.yml from the catalogue and exit

Example (a mutation test on a copy of the catalogue)::

    python -m sam book build --catalogue /tmp/cat.yml --outdir /tmp/gen --no-html --no-chapters
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

from sam.core.atomicio import atomic_path, temp_name, write_bytes, write_text
from sam.core.dirlock import LOCK_NAME, check_unlocked, folder_lock
from sam.book.owned import check_owned, clear_owned, files_in, read_record, write_record
from sam.book.catalogue import CATALOGUE_PATH, REPO_ROOT

__all__ = [
    "TEMPLATE",
    "EXCLUDE",
    "CHAPTER_WAVES",
    "FIGURE_WAVE",
    "FINAL",
    "load_structure",
    "load_root",
    "structure_names",
    "Job",
    "BuildError",
    "common_inputs",
    "code_inputs",
    "figure_jobs",
    "chapter_jobs",
    "final_jobs",
    "plan",
    "needs_run",
    "with_reads",
    "reserved_ids",
    "check_outdir",
    "execute_job",
    "schedule",
    "run_jobs",
    "toc_yaml",
    "gallery_markdown",
    "vendor_assets",
    "html_inputs_hash",
    "build_html",
    "lighten_html",
    "strip_notebook_images",
    "main",
]

NOTEBOOKS = REPO_ROOT / "notebooks"
TEMPLATE = NOTEBOOKS / "trajectory.ipynb"
DEFAULT_OUTDIR = REPO_ROOT / "book" / "generated"
TOC_PATH = REPO_ROOT / "_toc.yml"
BUILD_DIR = REPO_ROOT / "_build"
VENDOR_DIR = REPO_ROOT / "book" / "_static" / "vendor"
NODE_MODULES = REPO_ROOT / "node_modules"
HASHES = ".hashes.json"
PROVENANCE = "provenance.json"
KERNEL = "python3"

#: Templates in ``notebooks/`` that are not chapters (never executed as such).
EXCLUDE = frozenset({"trajectory"})
#: Chapters that must run after others (they read what those wrote), by wave; every chapter not listed here
#: is in the first wave (0). The analysis chapter and the ledger read the robustness chapter's studies; the
#: figure pages (:data:`FIGURE_WAVE`) read those and the ledger (each page's box of the claims that use it);
#: the conclusions and the landing page (``findings``, the book's root) read the figure pages.
CHAPTER_WAVES = (("analysis", "ledger"), (), ("conclusions", "findings"))
#: The wave of the figure pages.
FIGURE_WAVE = 2
#: Run last and alone: reports the execution of all the others.
FINAL = ("provenance",)

#: What a figure notebook writes next to ``<id>.ipynb`` (its declared outputs, checked by :func:`needs_run`).
FIGURE_OUTPUTS = (".json", ".npz", ".drift.png")
#: What each chapter writes into the output folder next to its notebook (its declared outputs,
#: checked by :func:`needs_run`; their names are reserved: :data:`sam.book.catalogue.RESERVED_IDS`).
CHAPTER_WRITES = {
    "collisions": ("collisions.json",),
    "ledger": ("ledger.json",),
    "paper_code": ("paper_code.json",),
    "periodic_orbits": ("periodic_orbits.json", "periodic_orbits.csv"),
    "poincare": ("poincare.json",),
    "robustness": ("robustness.json",),
}
#: Stands for "the report ``<id>.json`` of every catalogue figure" in :data:`CHAPTER_READS`.
FIGURE_REPORTS = "<figure>.json"
#: What a chapter reads from the output folder (written by an earlier wave): hashed, by content, when
#: the chapter's wave starts (:func:`with_reads`). Found by reading the notebooks and their modules.
CHAPTER_READS = {
    "analysis": ("robustness.json",),
    "ledger": ("collisions.json", "periodic_orbits.json", "poincare.json", "robustness.json"),
    "conclusions": ("ledger.json", "robustness.json", FIGURE_REPORTS),
}
#: What every figure page reads from the output folder: its robustness study and the ledger (for its box).
FIGURE_READS = ("robustness.json", "ledger.json")
#: Files of the repository a chapter reads besides its notebook and the catalogue (part of its hash).
REPO_INPUTS = {"ledger": (REPO_ROOT / "book" / "claims.yml",)}
#: Folders of the repository the build's output folder may not be in (it would overwrite a source).
PROTECTED_DIRS = ("notebooks", "sam", "tests/baselines", "tests")

#: The book's structure (parts and chapters): data in ``book/chapters.yml``.
CHAPTERS_PATH = REPO_ROOT / "book" / "chapters.yml"
#: Caption of the part that collects the chapters ``book/chapters.yml`` does not name.
UNLISTED = object()


def load_root(path=None) -> tuple:
    """The names of the book's root page, in order of preference, from ``root:`` of ``book/chapters.yml``
    (a name or a list of names; the first that exists is the root), default ``("intro",)``."""
    import yaml

    path = Path(path or CHAPTERS_PATH)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return ("intro",)
    root = data.get("root", "intro") if isinstance(data, dict) else "intro"
    names = [root] if isinstance(root, str) else root
    if not isinstance(names, list) or not names or not all(isinstance(n, str) and n for n in names):
        raise ValueError(f"{path}: root must be a page name or a list of names (got {root!r})")
    return tuple(names)


def structure_names(repo: Path = REPO_ROOT) -> set[str]:
    """The names ``book/chapters.yml`` may use: the chapter templates ``notebooks/<name>.ipynb``
    (:func:`chapter_names` and :data:`FINAL`), the pages ``book/<name>.md`` and ``gallery``."""
    repo = Path(repo)
    return (set(chapter_names(repo / "notebooks")) | {n for n in FINAL if (repo / "notebooks" / f"{n}.ipynb").exists()}
            | {p.stem for p in (repo / "book").glob("*.md")} | {"gallery"})


def load_structure(path=None, repo=None):
    """``(intro, parts)`` from ``book/chapters.yml``.

    ``intro`` is ``(caption, page names)``; ``parts`` a tuple of
    ``(caption, chapter names)`` in order, where the names are
    :data:`UNLISTED` for the part marked ``unlisted: true``. Raises
    ``ValueError`` naming the file and the entry when the file is malformed,
    when a name is listed twice (jupyter-book would fail on the duplicate only
    at the end of the build), or, for the repository's own file (or with
    ``repo``), when a name is no chapter or page of ``repo``
    (:func:`structure_names`): a typo would otherwise move that chapter to the
    unlisted part without a word.
    """
    import yaml

    if repo is None and path is None:
        repo = REPO_ROOT
    from sam.book import yamlfile

    path = Path(path or CHAPTERS_PATH)
    try:
        data = yamlfile.read_yaml(path)  # within a size and alias budget
    except yamlfile.YAMLBudgetError:
        raise
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ValueError(f"{path}: cannot be read as YAML ({' '.join(str(exc).split())})") from None

    def names(v, where):
        if not isinstance(v, list) or not all(isinstance(n, str) and n for n in v):
            raise ValueError(f"{path}: {where} must be a list of names (got {v!r})")
        return tuple(v)

    if not isinstance(data, dict) or not isinstance(data.get("intro"), dict) or not isinstance(data.get("parts"), list):
        raise ValueError(f"{path}: needs 'intro:' (caption, pages) and 'parts:' (a list)")
    intro = (str(data["intro"].get("caption", "")), names(data["intro"].get("pages"), "intro.pages"))
    parts, unlisted = [], 0
    for i, p in enumerate(data["parts"]):
        if not isinstance(p, dict) or not isinstance(p.get("caption"), str) or not p["caption"]:
            raise ValueError(f"{path}: parts[{i}] needs a 'caption' (got {p!r})")
        if p.get("unlisted") is True:
            unlisted += 1
            parts.append((p["caption"], UNLISTED))
        else:
            parts.append((p["caption"], names(p.get("chapters"), f"parts[{i}] ({p['caption']}).chapters")))
    if unlisted != 1:
        raise ValueError(f"{path}: exactly one part must have 'unlisted: true' (found {unlisted})")
    listed = [(n, "intro.pages") for n in intro[1]] + [
        (n, f"parts[{i}] ({caption}).chapters") for i, (caption, ns) in enumerate(parts) if ns is not UNLISTED for n in ns]
    seen = {}
    for n, where in listed:
        if n in seen:
            raise ValueError(f"{path}: {where}: {n!r} is listed twice (also in {seen[n]}); a page has one place")
        seen[n] = where
    if repo is not None:
        known = structure_names(repo)
        for n, where in listed:
            if n not in known:
                raise ValueError(f"{path}: {where}: no chapter or page named {n!r} (a typo?); known: "
                                 f"{', '.join(sorted(known))}")
    return intro, tuple(parts)


class BuildError(RuntimeError):
    """A build step failed; the message says which and why (exit status 1)."""


@dataclass(frozen=True)
class Job:
    """One notebook to execute."""

    name: str
    kind: str  # "figure", "chapter" or "final"
    template: Path
    output: Path
    parameters: dict = field(default_factory=dict)
    input_hash: str = ""
    title: str = ""
    wave: int = 0
    #: Files (names in the output folder) the job writes besides ``output``.
    outputs: tuple = ()
    #: Files (names in the output folder) the job reads; hashed by :func:`with_reads` when its wave starts.
    reads: tuple = ()

    def declared(self) -> tuple:
        """Every output the job declares: its notebook and :attr:`outputs` (names in the output folder)."""
        return (self.output.name, *self.outputs)


#: What a notebook name (a figure id or a chapter name) may be: it names the
#: output files, so no ``/``, no leading ``.`` (the schema of the catalogue,
#: ``sam/book/figures.schema.json``, declares the same pattern for figure ids).
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")


def output_path(outdir: Path, name: str, suffix: str = ".ipynb") -> Path:
    """``<outdir>/<name><suffix>``, refused (``ValueError``) unless ``name``
    matches :data:`NAME_RE` and the resolved path lies directly inside ``outdir``."""
    if not isinstance(name, str) or not NAME_RE.fullmatch(name):
        raise ValueError(f"notebook name {name!r} is not allowed: use 1 to 100 letters, digits, '.', '_' or '-', "
                         f"starting with a letter or digit")
    out = Path(outdir)
    path = out / f"{name}{suffix}"
    if path.resolve().parent != out.resolve():
        raise ValueError(f"output {path} of notebook {name!r} would lie outside the output folder {out}")
    return path


# -- hashing -----------------------------------------------------------------
def _sha(*chunks) -> str:
    h = hashlib.sha256()
    for c in chunks:
        if isinstance(c, str):
            c = c.encode("utf-8")
        h.update(hashlib.sha256(c).digest())
    return h.hexdigest()


#: Bump when this module changes how a notebook is executed or post-processed
#: (its own source is not part of the hash, so editing the build script does
#: not re-execute every notebook).
EXECUTION_VERSION = "2"


def common_inputs(repo: Path = REPO_ROOT) -> str:
    """Hash of what every notebook depends on besides the modules it imports (:func:`code_inputs`):
    :data:`EXECUTION_VERSION` and ``requirements.txt``."""
    parts = ["execution-version", EXECUTION_VERSION]
    req = Path(repo) / "requirements.txt"
    parts += ["requirements.txt", req.read_bytes() if req.exists() else b""]
    return _sha(*parts)


def _code_cells(path: Path) -> list[str]:
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    return ["".join(c.get("source", "")) for c in data.get("cells", []) if c.get("cell_type") == "code"]


def code_inputs(template: Path, repo: Path = REPO_ROOT, index=None) -> str:
    """Hash of the package's sources that the notebook ``template`` imports: the import closure of its
    code cells (:func:`sam.core.imports.closure_of_sources`: followed through the package's modules,
    relative imports and the lazy names of ``sam/__init__.py`` included), or every source
    of the package (``sam/**/*.py``) when an import cannot be resolved. This module is left out (see
    :data:`EXECUTION_VERSION`). ``index``: a :class:`sam.core.imports.PackageIndex` of ``repo/sam``,
    shared by the notebooks of one plan."""
    from sam.core.imports import PackageIndex, closure_of_sources, sources_hash

    pkg = Path(repo) / "sam"
    index = index if index is not None else PackageIndex(pkg)
    modules = closure_of_sources(_code_cells(template), index)
    from sam.core.paths import PACKAGE

    own = Path(__file__).resolve().relative_to(PACKAGE)
    skip = {n for n, f in index.files.items() if f.relative_to(pkg) == own}
    closure = set(index.files if modules is None else modules) - skip
    return _sha("modules", "all" if modules is None else "closure", sources_hash(closure, index))


def _code_index(repo: Path | None = None):
    from sam.core.imports import PackageIndex

    return PackageIndex(Path(REPO_ROOT if repo is None else repo) / "sam")


def _nb_source(path: Path) -> bytes:
    """The notebook's cells' sources and tags (not outputs, not metadata noise)."""
    data = json.loads(path.read_text(encoding="utf-8"))
    cells = [(c.get("cell_type"), "".join(c.get("source", "")), c.get("metadata", {}).get("tags", []))
             for c in data.get("cells", [])]
    return json.dumps(cells, sort_keys=True).encode("utf-8")


# -- planning ----------------------------------------------------------------
def figure_jobs(catalogue=None, outdir: Path = DEFAULT_OUTDIR, common: str | None = None) -> list[Job]:
    """One job per catalogue entry, in catalogue order."""
    from sam.book.catalogue import load_catalogue

    common = common if common is not None else common_inputs()
    template = _nb_source(TEMPLATE)
    code = code_inputs(TEMPLATE, REPO_ROOT, _code_index())
    jobs = []
    for e in load_catalogue(catalogue):
        params = {**e.parameters(), "outdir": "."}
        # the title is the page's
        h = _sha("figure", common, code, template, json.dumps(params, sort_keys=True), e.title)
        jobs.append(Job(e.id, "figure", TEMPLATE, output_path(outdir, e.id), params, h,
                        title=e.title, wave=FIGURE_WAVE,
                        outputs=tuple(f"{e.id}{x}" for x in FIGURE_OUTPUTS), reads=FIGURE_READS))
    return jobs


def chapter_names(notebooks: Path = NOTEBOOKS) -> list[str]:
    """Chapter templates: ``notebooks/*.ipynb`` minus the template, :data:`EXCLUDE`."""
    return sorted(p.stem for p in notebooks.glob("*.ipynb") if p.stem not in EXCLUDE and p.stem not in FINAL)


def _wave(name: str) -> int:
    for i, wave in enumerate(CHAPTER_WAVES, start=1):
        if name in wave:
            return i
    return 0


def chapter_jobs(catalogue=None, outdir: Path = DEFAULT_OUTDIR, common: str | None = None,
                 notebooks: Path = NOTEBOOKS) -> list[Job]:
    """One job per chapter template, ordered by wave then name."""
    from sam.book.catalogue import load_catalogue

    common = common if common is not None else common_inputs()
    cat = Path(catalogue or CATALOGUE_PATH).read_bytes()
    reports = None
    names = sorted(chapter_names(notebooks), key=lambda n: (_wave(n), n))
    index = _code_index()
    jobs = []
    for name in names:
        w = _wave(name)
        earlier = [_nb_source(notebooks / f"{n}.ipynb") for n in names if _wave(n) < w]
        if w > FIGURE_WAVE:  # it reads the figure pages
            earlier.append(_nb_source(TEMPLATE))
        repo_files = [x for p in REPO_INPUTS.get(name, ()) for x in (str(p.name), _read_or_missing(p))]
        code = code_inputs(notebooks / f"{name}.ipynb", REPO_ROOT, index)
        h = _sha("chapter", common, code, cat, _nb_source(notebooks / f"{name}.ipynb"), *earlier, *repo_files)
        reads = []
        for r in CHAPTER_READS.get(name, ()):
            if r == FIGURE_REPORTS:
                if reports is None:
                    reports = [f"{e.id}.json" for e in load_catalogue(catalogue)]
                reads += reports
            else:
                reads.append(r)
        jobs.append(Job(name, "chapter", notebooks / f"{name}.ipynb", output_path(outdir, name),
                        {}, h, wave=w, outputs=CHAPTER_WRITES.get(name, ()), reads=tuple(reads)))
    return jobs


def _read_or_missing(path: Path) -> bytes:
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        return b"\0missing"


def with_reads(job: Job) -> Job:
    """``job`` with the content of every file it reads from the output folder (:attr:`Job.reads`) in its hash.

    Called when the job's wave starts, after the earlier waves wrote those files.
    """
    if not job.reads:
        return job
    from dataclasses import replace

    folder = job.output.parent
    parts = [x for name in job.reads for x in (name, _read_or_missing(folder / name))]
    return replace(job, input_hash=_sha("reads", job.input_hash, *parts))


def _file_sha(path: Path):
    """The sha256 of a file, or ``None`` when there is none."""
    try:
        with open(path, "rb") as fh:
            return hashlib.file_digest(fh, "sha256").hexdigest()
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        return None


def _git_commit(repo: Path = REPO_ROOT) -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True, timeout=10)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def final_jobs(outdir: Path = DEFAULT_OUTDIR, common: str | None = None, notebooks: Path = NOTEBOOKS) -> list[Job]:
    """The :data:`FINAL` notebooks that exist; hashed after the others ran."""
    common = common if common is not None else common_inputs()
    jobs = []
    for name in FINAL:
        src = notebooks / f"{name}.ipynb"
        if not src.exists():
            continue
        # what the others recorded (not the final notebooks' own entries,
        # which change each time they run)
        prov = _load_json(Path(outdir) / PROVENANCE)
        others = {k: v for k, v in prov.get("notebooks", {}).items() if k not in FINAL}
        prov_bytes = json.dumps(others, sort_keys=True)
        code = code_inputs(src, REPO_ROOT, _code_index())
        h = _sha("final", common, code, _nb_source(src), prov_bytes, _git_commit())
        jobs.append(Job(name, "final", src, output_path(outdir, name), {}, h, wave=len(CHAPTER_WAVES) + 1))
    return jobs


def plan(catalogue=None, outdir: Path = DEFAULT_OUTDIR, chapters: bool = True) -> list[Job]:
    """Figure jobs then chapter jobs (the final ones are planned after these ran).

    Every output path is checked (:func:`output_path`) and a figure id may not
    be a chapter's name, before any notebook runs (``ValueError``).
    """
    common = common_inputs()
    jobs = figure_jobs(catalogue, outdir, common)
    if chapters:
        jobs += chapter_jobs(catalogue, outdir, common)
    reserved = reserved_ids()
    for j in jobs:
        if j.kind == "figure" and j.name in reserved:
            raise ValueError(f"figure id {j.name!r} is reserved (a chapter or page of the book writes that name); "
                             f"choose another id")
    return jobs


def reserved_ids() -> frozenset:
    """Names a figure id may not take (:func:`sam.book.catalogue.reserved_ids`, the chapters, the final pages)."""
    from sam.book.catalogue import reserved_ids as catalogue_reserved

    return catalogue_reserved(NOTEBOOKS) | set(chapter_names()) | set(FINAL) | {"gallery"} | {
        Path(f).stem for names in CHAPTER_WRITES.values() for f in names}


def check_outdir(path) -> Path:
    """Refuse (``ValueError`` naming ``--outdir``) an output folder in the sources: the repository's root,
    ``notebooks/``, ``sam/``, ``tests/`` or the baselines (symbolic links resolved). Returns the real path."""
    real = Path(os.path.realpath(path))
    root = Path(os.path.realpath(REPO_ROOT))
    if real == root:
        raise ValueError(f"--outdir {path}: is the repository's root; the build writes into a folder of its own "
                         f"(default {DEFAULT_OUTDIR.relative_to(REPO_ROOT)})")
    for rel in PROTECTED_DIRS:
        folder = root / rel
        if real == folder or real.is_relative_to(folder):
            raise ValueError(f"--outdir {path}: lies in {rel}/, whose files the build would overwrite; "
                             f"choose a folder outside notebooks/, sam/ and tests/")
    return real


def check_build_folder(path) -> None:
    """Refuse (``ValueError`` naming ``--outdir``) a folder that is not empty and holds no build record
    (:data:`HASHES`): the build writes ``<id>.ipynb``, ``ledger.json``, ... by name, and would overwrite a
    user's files of those names (``--outdir ~/Documents``, ``--outdir /etc``)."""
    p = Path(path)
    if not p.is_dir() or (p / HASHES).is_file():
        return
    with os.scandir(p) as it:  # the first entries are enough
        first = sorted(e.name for _, e in zip(range(4), it) if e.name != LOCK_NAME)
    if first:
        listed = ", ".join(first[:3]) + (" and more" if len(first) > 3 else "")
        raise ValueError(f"--outdir {path}: is not empty and is not a book build's folder (no {HASHES}; it holds "
                         f"{listed}); choose an empty or new folder: the build would overwrite files by name")


def _load_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _write_json(path: Path, data: dict) -> None:
    write_text(path, json.dumps(data, indent=1, sort_keys=True) + "\n")


def needs_run(job: Job, hashes: dict) -> bool:
    """True unless the record of the job's last successful run (``hashes[job.name]``) has the job's
    input hash and every output the job declares (:meth:`Job.declared`) is as that run left it (the
    same sha256, or still absent)."""
    rec = hashes.get(job.name)
    if not isinstance(rec, dict) or rec.get("input") != job.input_hash:
        return True
    outputs = rec.get("outputs")
    if not isinstance(outputs, dict) or set(outputs) != set(job.declared()) or outputs.get(job.output.name) is None:
        return True
    folder = job.output.parent
    return any(_file_sha(folder / name) != sha for name, sha in outputs.items())


# -- execution ---------------------------------------------------------------
#: The label of the collapsed block that holds a chapter's parameters cell.
PARAMETERS_PROMPT = ("Parameters of this page", "Hide the parameters of this page")


def _postprocess(path: Path, title: str) -> None:
    """Hide the injected-parameters cell (``remove-cell``), fold the parameters cell into a collapsed block
    labelled :data:`PARAMETERS_PROMPT` (``hide-input``, unless the template removes it) and set the page title."""
    import nbformat

    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        tags = cell.metadata.setdefault("tags", [])
        if "injected-parameters" in tags and "remove-cell" not in tags:
            tags.append("remove-cell")
        elif "parameters" in tags and not any(t.startswith(("remove-", "hide-")) for t in tags):
            tags.append("hide-input")
            cell.metadata.setdefault("mystnb", {}).update(
                {"code_prompt_show": PARAMETERS_PROMPT[0], "code_prompt_hide": PARAMETERS_PROMPT[1]})
    if title:
        for cell in nb.cells:
            if cell.cell_type == "markdown":
                lines = cell.source.split("\n")
                if lines and lines[0].startswith("# "):
                    lines[0] = "# " + title
                    cell.source = "\n".join(lines)
                break
    nbformat.write(nb, path)


def _cell_summary(source: str, limit: int = 12) -> str:
    """The failing cell in at most ``limit`` lines: its first two and its last ones (a cell's imports come first,
    the work that fails after them)."""
    lines = source.rstrip().split("\n")
    if len(lines) > limit:
        tail = limit - 3
        lines = lines[:2] + [f"... ({len(lines) - 2 - tail} lines)"] + lines[-tail:]
    return "\n".join("    " + ln for ln in lines)


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def _failing_line(traceback) -> str:
    """The first ``---->`` line of an IPython traceback (the line of the cell
    that raised), or "" (e.g. with ``%xmode Minimal``)."""
    for chunk in traceback or []:
        for line in _ANSI.sub("", chunk).splitlines():
            if line.lstrip().startswith("---->"):
                return "raised at:" + line.strip()[5:] + "\n"
    return ""


def execute_job(job: Job, env: dict | None = None) -> dict:
    """Execute one job with papermill; never raises for a notebook error.

    Returns ``{"name", "ok", "seconds", "error"}`` where ``error`` is ``None``
    or a short text: the failing cell and ``ename: evalue``.
    """
    os.environ.update(env or {})
    job.output.parent.mkdir(parents=True, exist_ok=True)
    # The kernel's own chatter (TCP warning, interrupt at shutdown) goes to a
    # log file next to the outputs instead of the build's terminal.
    logdir = job.output.parent / ".logs"
    logdir.mkdir(exist_ok=True)
    saved_err = os.dup(2)
    cpu0 = _cpu_seconds()
    with open(logdir / f"{job.name}.stderr", "w") as log:
        os.dup2(log.fileno(), 2)
        try:
            res = _execute(job)
        finally:
            os.dup2(saved_err, 2)
            os.close(saved_err)
    res["cpu_seconds"] = _cpu_seconds() - cpu0
    return res


def _cpu_seconds() -> float:
    """CPU seconds (user + system) of this process and its finished children (the kernels it ran)."""
    import resource

    return sum(u.ru_utime + u.ru_stime for u in (resource.getrusage(resource.RUSAGE_SELF),
                                                 resource.getrusage(resource.RUSAGE_CHILDREN)))


def _execute(job: Job) -> dict:
    import papermill
    from papermill.exceptions import PapermillExecutionError

    import warnings

    t0 = time.perf_counter()
    # Executed into a temporary file next to the output and renamed when
    # complete (sam.core.atomicio): an interrupted or failed execution never
    # leaves a half-done notebook under its final name. A failed one is kept
    # as .logs/<name>.failed.ipynb for inspection.
    failed = job.output.parent / ".logs" / f"{job.name}.failed.ipynb"
    tmp = temp_name(job.output)
    try:
        with warnings.catch_warnings():  # the temporary name does not end in .ipynb
            warnings.filterwarnings("ignore", message="The specified file .* does not end in")
            papermill.execute_notebook(
                str(job.template),
                str(tmp),
                parameters=job.parameters or None,
                kernel_name=KERNEL,
                cwd=str(job.output.parent),
                progress_bar=False,
                log_output=False,
                request_save_on_cell_execute=False,
                # every output is in hand when the last cell has run (and every file the kernel wrote is
                # closed): stop the kernel at once instead of its graceful shutdown (0.3 s a notebook)
                shutdown_kernel="immediate",
            )
        _postprocess(tmp, job.title)
        with atomic_path(job.output) as final_tmp:
            os.replace(tmp, final_tmp)  # fsync-ed and renamed by atomic_path
    except PapermillExecutionError as exc:
        err = (f"cell {exc.cell_index} (In [{exc.exec_count}]):\n{_cell_summary(exc.source)}\n"
               f"{_failing_line(exc.traceback)}{exc.ename}: {exc.evalue}")
        return _failed(job, tmp, failed, t0, err)
    except BaseException as exc:  # kernel died, bad template, interrupted, ...
        res = _failed(job, tmp, failed, t0, f"{type(exc).__name__}: {exc}")
        if not isinstance(exc, Exception):
            raise
        return res
    failed.unlink(missing_ok=True)
    return {"name": job.name, "ok": True, "seconds": time.perf_counter() - t0, "error": None}


def _failed(job: Job, tmp: Path, failed: Path, t0: float, error: str) -> dict:
    """Move papermill's partial output (if any) to ``failed``, never to the final name."""
    if tmp.exists():
        failed.parent.mkdir(parents=True, exist_ok=True)
        os.replace(tmp, failed)
        error += f"\n(the executed notebook up to the failure: {failed})"
    return {"name": job.name, "ok": False, "seconds": time.perf_counter() - t0, "error": error}


def _record(outdir: Path, job: Job, result: dict) -> None:
    hashes = _load_json(outdir / HASHES)
    hashes[job.name] = {"input": job.input_hash,
                        "outputs": {name: _file_sha(Path(outdir) / name) for name in job.declared()}}
    _write_json(outdir / HASHES, hashes)
    prov = _load_json(outdir / PROVENANCE)
    prov.setdefault("notebooks", {})[job.name] = {
        "kind": job.kind,
        "template": str(job.template.relative_to(REPO_ROOT)) if job.template.is_relative_to(REPO_ROOT)
        else str(job.template),
        "seconds": round(result["seconds"], 3),
        "executed_at": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "input_hash": job.input_hash,
    }
    _write_json(outdir / PROVENANCE, prov)


#: Execution seconds of the longest chapters on this project's 2-core machine, used only to order a
#: cold build (no recorded times yet) so that the longest start first.
COLD_SECONDS = {"atlas": 90.0, "periodic_orbits": 60.0, "robustness": 40.0, "paper_code": 25.0, "pulleys": 20.0, "collisions": 13.0}
#: Guessed seconds of a notebook with no recorded time and no :data:`COLD_SECONDS` entry, per kind.
COLD_GUESS = {"figure": 5.0, "chapter": 10.0}


def schedule(jobs: list[Job], outdir: Path) -> list[Job]:
    """Start order: by wave, and within a wave longest first (longest-processing-time scheduling).

    A notebook's length is its last recorded execution time; without one
    (a cold build) :data:`COLD_SECONDS`, else :data:`COLD_GUESS` for its
    kind. Within the first wave the long chapters start at once and the short
    ones fill the workers at the end. Ties keep plan order.
    """
    prov = _load_json(Path(outdir) / PROVENANCE).get("notebooks", {})

    def key(ij):
        i, j = ij
        seconds = prov.get(j.name, {}).get("seconds")
        if seconds is None:
            seconds = COLD_SECONDS.get(j.name, COLD_GUESS.get(j.kind, COLD_GUESS["chapter"]))
        return (j.wave, -float(seconds), i)

    return [j for _, j in sorted(enumerate(jobs), key=key)]


def _prune(outdir: Path, names: set) -> None:
    """Forget (hashes, provenance) notebooks that are no longer planned, e.g. a
    figure removed from the catalogue; their stale outputs are not in the TOC."""
    for fname, getter in ((HASHES, lambda d: d), (PROVENANCE, lambda d: d.get("notebooks", {}))):
        path = Path(outdir) / fname
        data = _load_json(path)
        table = getter(data)
        stale = set(table) - names
        if stale:
            for n in stale:
                del table[n]
            _write_json(path, data)


def _init_worker(parent_pid: int) -> None:  # pragma: no cover - runs in the pool's processes
    """A build worker: dies with the build (even by ``kill -9``), default SIGTERM and SIGHUP, ignores SIGINT.

    Ctrl-C signals the whole process group: the build handles it and stops
    the workers itself (no traceback from each). A worker's kernel follows its
    worker: jupyter_client gives it the worker's pid (``JPY_PARENT_PID``) and
    ipykernel exits when that parent is gone.
    """
    import signal

    from sam.core.children import die_with_parent

    if os.getpid() == parent_pid:  # not a process of its own (a thread pool, as in tests): nothing to set
        return
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent_pid)


def _stop_workers(pool: ProcessPoolExecutor, running: list) -> None:
    """Stop the pool's processes now (SIGTERM, then SIGKILL after 5 s) and remove the temporaries of
    ``running`` (their partial notebooks): nothing is renamed into the output folder after the build stops."""
    procs = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        with _suppress():
            p.terminate()
    deadline = time.monotonic() + 5.0
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            with _suppress():
                p.kill()
            p.join(5.0)
    for job in running:
        for tmp in job.output.parent.glob(f".{job.output.name}.*.tmp"):
            tmp.unlink(missing_ok=True)


def _suppress():
    import contextlib

    return contextlib.suppress(OSError, ValueError, AttributeError)


class BuildInterrupted(KeyboardInterrupt):
    """The build was stopped by a signal (``signum``): SIGINT (Ctrl-C), SIGTERM or SIGHUP."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def run_jobs(jobs: list[Job], outdir: Path, *, n_jobs: int = 2, force: bool = False, env: dict | None = None,
             counter: list | None = None, total: int | None = None, log=print) -> list[str]:
    """Execute the jobs that need it, ``n_jobs`` at a time, in :func:`schedule` order.

    A job of wave ``w`` starts only when every job of a lower wave that is
    executed in this run has finished (first-wave chapters are wave 0, the
    figures :data:`FIGURE_WAVE`), so a worker never idles at a phase boundary without need.
    Returns the names executed. Raises :class:`BuildError` at the first
    failure (no new job starts; the running ones finish and are recorded).
    """
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    hashes = _load_json(outdir / HASHES)
    counter = counter if counter is not None else [0]
    total = total if total is not None else len(jobs)
    todo = []
    for job in jobs:
        if job.reads or force or needs_run(job, hashes):  # one that reads earlier outputs: decided at its wave
            todo.append(job)
        else:
            counter[0] += 1
            log(f"[{counter[0]}/{total}] {job.name} skipped (unchanged)")
    executed, failures = [], []
    if not todo:
        return executed
    queue = schedule(todo, outdir)
    pool = ProcessPoolExecutor(max_workers=max(1, min(n_jobs, len(todo))), initializer=_init_worker,
                               initargs=(os.getpid(),))
    pending = {}
    try:
        while queue or pending:
            while queue and len(pending) < n_jobs and not failures:
                unfinished = queue + list(pending.values())
                ready = [j for j in queue if all(o.wave >= j.wave for o in unfinished)]
                if not ready:
                    break
                job = ready[0]
                queue.remove(job)
                if job.reads:  # every earlier wave has finished: what it reads is final now
                    job = with_reads(job)
                    if not force and not needs_run(job, hashes):
                        counter[0] += 1
                        log(f"[{counter[0]}/{total}] {job.name} skipped (unchanged)")
                        continue
                pending[pool.submit(execute_job, job, env)] = job
            if not pending:
                break
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                job = pending.pop(fut)
                res = fut.result()
                counter[0] += 1
                if res["ok"]:
                    _record(outdir, job, res)
                    executed.append(job.name)
                    cpu = f", CPU {res['cpu_seconds']:.1f} s" if "cpu_seconds" in res else ""
                    log(f"[{counter[0]}/{total}] {job.name} executed in {res['seconds']:.1f} s{cpu}")
                else:
                    failures.append((job, res))
                    log(f"[{counter[0]}/{total}] {job.name} FAILED after {res['seconds']:.1f} s")
            if failures:
                queue.clear()
    except BaseException:  # interrupted (Ctrl-C, SIGTERM, SIGHUP) or failing: stop the running notebooks now
        _stop_workers(pool, list(pending.values()))
        raise
    pool.shutdown(wait=True)
    if failures:
        msgs = [f"notebook {job.name} ({job.template.name} -> {job.output}) failed at {res['error']}"
                for job, res in failures]
        raise BuildError("\n".join(msgs))
    return executed


# -- generated pages ---------------------------------------------------------
def _md_pages(book: Path) -> set[str]:
    return {p.stem for p in book.glob("*.md")}


def toc_yaml(catalogue=None, repo: Path = REPO_ROOT, chapters=None) -> str:
    """The ``_toc.yml`` of the book, from the catalogue and the chapters.

    ``chapters`` (names) defaults to every chapter template present in
    ``notebooks/`` plus the :data:`FINAL` ones.
    """
    from sam.book.catalogue import load_catalogue, load_groups

    book = repo / "book"
    md = _md_pages(book)
    if chapters is None:
        chapters = set(chapter_names(repo / "notebooks")) | {
            n for n in FINAL if (repo / "notebooks" / f"{n}.ipynb").exists()}
    chapters = set(chapters)

    def page(name):
        if name == "gallery":
            return "book/generated/gallery"
        if name in chapters:
            return f"book/generated/{name}"
        if name in md:
            return f"book/{name}"
        return None

    root = next((page(n) for n in load_root(repo / "book" / "chapters.yml") if page(n)), "book/intro")

    lines = [
        "# The book's table of contents. GENERATED by `python -m sam book build --write-toc`",
        "# (the build rewrites it when it changes) from book/figures.yml and the chapters",
        "# present in notebooks/, in the parts of book/chapters.yml; a test checks it.",
        "# To add a chapter: put notebooks/<name>.ipynb in place (and its name in book/chapters.yml",
        "# for a part other than 'More chapters'), then run the command above.",
        "format: jb-book",
        f"root: {root}",
        "parts:",
    ]

    def part(caption, files):
        files = [f for f in files if f]
        if not files:
            return
        lines.append(f"  - caption: {json.dumps(caption)}")
        lines.append("    chapters:")
        lines.extend(f"      - file: {f}" for f in files)

    intro, parts = load_structure(repo / "book" / "chapters.yml", repo=repo)
    part(intro[0], [page(n) for n in intro[1] if page(n) != root])
    groups = load_groups(catalogue)
    entries = load_catalogue(catalogue)
    for gid, g in groups.items():
        part(f"Figures: {g.title}", [f"book/generated/{e.id}" for e in entries if e.group == gid])
    named = ({n for _, names in parts if names is not UNLISTED for n in names} | set(intro[1])
             | set(load_root(repo / "book" / "chapters.yml")))
    for caption, names in parts:
        part(caption, [page(n) for n in (sorted(chapters - named) if names is UNLISTED else names)])
    return "\n".join(lines) + "\n"


def _launch_table(members, catalogue=None) -> list[str]:
    """Markdown lines: each entry's mu, theta0 and the parameters that differ
    from the catalogue's ``defaults:`` (the paper's), with units."""
    from sam.book import yamlfile
    from sam.book.catalogue import PARAMETERS
    from sam.book.chapters.trajectory import PARAMETER_DOC

    defaults = yamlfile.read_yaml(catalogue or CATALOGUE_PATH).get("defaults", {})
    units = {n: u for n, u, _ in PARAMETER_DOC}
    rows = []
    for e in members:
        fmt = {"-": "{v:g}", "fraction of r0": "{v:g} (fraction of r0)"}
        other = [fmt.get(units[k], "{v:g} " + units[k]).format(v=getattr(e, k)).join([f"{k} = ", ""])
                 for k in PARAMETERS if k not in ("mu", "theta0") and k in defaults
                 and getattr(e, k) != float(defaults[k])]
        rows.append(f"| [{e.id}]({e.id}.ipynb) | {e.mu:g} | {e.theta0:g} | {', '.join(other) or 'none'} |")
    return ["| figure | mu | theta0 (deg) | other parameters that differ from the paper's defaults |",
            "|---|---|---|---|", *rows, ""]


def gallery_markdown(catalogue=None, outdir: Path = DEFAULT_OUTDIR) -> str:
    """The gallery page: the paper's twelve images against this book's (one table, from the homes the figure pages
    read: :func:`sam.book.pages.figurebox.gallery_table`), then every catalogue figure, grouped, glued from its page."""
    from sam.book.pages import figurebox
    from sam.book.catalogue import load_catalogue, load_groups
    from sam.book.pages.report import markdown_table
    from sam.book.chapters.robustness import load_studies
    from sam.core.figures import paper_title

    groups = load_groups(catalogue)
    entries = load_catalogue(catalogue)
    table = markdown_table(*figurebox.gallery_table(entries, load_studies(outdir, entries),
                                                    figurebox.load_ledger(outdir)))
    out = [
        "# Gallery",
        "",
        "## The paper's twelve images, paper vs here",
        "",
        "Each of the seed paper's images in its order (its six reproductions of the Wikipedia article's figures, then "
        "its six own trajectories): its caption as printed, the claims of the ledger that use it with their verdicts, "
        "and what this book's rebuilt figure shows, with the robustness verdict of its outcome.",
        "",
        table,
        "",
        "Every figure of the book, shown as on its own page, grouped as in the catalogue of figures.",
        "Under each figure: the caption the paper's program puts",
        "on it (for the paper's figures, the paper's caption), the outcome and the time up to which",
        "the paper's RK4 and DOP853 agree, all from this build. Click a title for the full page.",
        "",
    ]
    for gid, g in groups.items():
        members = [e for e in entries if e.group == gid]
        if not members:
            continue
        out += [f"## {g.title}", "", f"Source: {g.source}.", ""]
        if "INFERRED" in g.source.upper():
            out += ["```{note}", "The parameters of this group are inferred, not read from the source;"
                    " see the source line above.", "```", ""]
        elif "not read from" in g.source:
            out += ["```{note}", "The parameters of this group are chosen here, not read from the source;"
                    " see the source line above and the [methods](../methods.md).", "```", ""]
        out += _launch_table(members, catalogue)
        out += ["::::{grid} 1 2 2 3", ":gutter: 2", ""]
        for e in members:
            caption = paper_title(e.mu, e.r0, e.theta0, e.t_max).replace("$", "")
            caption = caption.replace("\\mu", "mu").replace("\\theta_0", "theta0").replace("^\\circ", " deg")
            caption = caption.replace("t_{max}", "t_max")
            doc = f"{e.id}.ipynb"
            out += [
                f":::{{grid-item-card}} [{e.id}]({doc})",
                "",
                f"```{{glue:any}} {e.id}/figure",
                f":doc: {doc}",
                "```",
                "",
                f"{caption}",
                "",
                f"Outcome {{glue:text}}`{doc}::{e.id}/status:s` at t = {{glue:text}}`{doc}::{e.id}/t_end:.2f` s; "
                f"RK4 and DOP853 agree (to the tolerance of its page) up to "
                f"t = {{glue:text}}`{doc}::{e.id}/agreement_time:.2f` s.",
                ":::",
                "",
            ]
        out += ["::::", ""]
    return "\n".join(out)


# -- offline JavaScript ------------------------------------------------------
#: Files copied into ``book/_static/vendor/``: destination -> source under node_modules.
VENDOR_FILES = {
    "require.min.js": "requirejs/require.js",
}
VENDOR_TREES = {
    # MathJax 3: the combined tex-chtml component and what it loads on demand.
    "mathjax": ("mathjax/es5", ("tex-chtml.js", "input", "output/chtml", "ui", "a11y", "adaptors", "sre")),
    # The ipywidgets HTML manager (AMD build) and the fonts it references.
    "html-manager": ("@jupyter-widgets/html-manager/dist", ("embed-amd.js", "*.woff2", "*.woff", "*.ttf", "*.eot", "*.svg")),
}
#: CDN hosts that must not appear in what the book serves.
CDN_RE = re.compile(r"https?://(?:cdn\.jsdelivr\.net|unpkg\.com|cdnjs\.cloudflare\.com|fonts\.googleapis\.com"
                    r"|fonts\.gstatic\.com|[a-z0-9.-]*\bcdn\b[a-z0-9.-]*)/?", re.I)
#: Replacement of a CDN address inside a vendored file: a local path that does
#: not exist, so a fall-back load fails offline instead of reaching the network.
LOCAL_FALLBACK = "./offline-no-remote/"


def _patch_cdn(path: Path) -> int:
    text = path.read_text(encoding="utf-8", errors="surrogateescape")
    new, n = CDN_RE.subn(LOCAL_FALLBACK, text)
    if n:
        write_bytes(path, new.encode("utf-8", errors="surrogateescape"))
    return n


#: The vendor folder's record of the files the build copied into it (:mod:`sam.book.owned`).
VENDOR_RECORD = ".sam-vendor.json"
_VENDOR_KIND = "sam-vendored-javascript"
_VENDOR_WHAT = "the build's vendoring of MathJax, require.js and the ipywidgets HTML manager"


def vendor_owned(dest: Path = VENDOR_DIR):
    """The files of ``dest`` that :func:`vendor_assets` wrote (its record), or ``None`` when it has none.

    A folder vendored before the record existed (its ``.source`` stamp, a SHA-256) counts as the
    build's for the files of the vendored layout only (``require.min.js``, ``mathjax/``, ``html-manager/``).
    """
    dest = Path(dest)
    rec = read_record(dest / VENDOR_RECORD, _VENDOR_KIND)
    if rec is not None:
        return rec | {VENDOR_RECORD}
    stamp = dest / ".source"
    try:
        legacy = stamp.is_file() and re.fullmatch(r"[0-9a-f]{64}\s*", stamp.read_text(errors="replace")) is not None
    except OSError:
        legacy = False
    if legacy:
        tops = set(VENDOR_FILES) | set(VENDOR_TREES) | {".source"}
        return {f for f in files_in(dest) if f.split("/")[0] in tops}
    return None


def check_vendor_dir(dest: Path | None = None) -> None:
    """Refuse (``ValueError``, one line) a vendor folder (default :data:`VENDOR_DIR`) holding a file the
    build did not copy there."""
    dest = Path(dest or VENDOR_DIR)
    check_owned(Path(dest).parent, (Path(dest).name,),
                {f"{Path(dest).name}/{f}" for f in (vendor_owned(dest) or ())} if Path(dest).is_dir() else set(),
                "vendor folder", _VENDOR_WHAT)


def vendor_assets(node_modules: Path = NODE_MODULES, dest: Path = VENDOR_DIR, log=print) -> Path:
    """Copy the pinned JavaScript into ``dest`` and neutralise CDN addresses in it.

    The new set is built aside and swapped in whole (:func:`sam.core.atomicio.replace_dir`); the files
    the previous one copied (its record, :data:`VENDOR_RECORD`) are the only ones deleted, and a folder
    holding any other file is refused. Raises :class:`BuildError` when ``node_modules`` lacks a package
    (run ``npm ci``) or ``dest`` holds a file that is not the build's.
    """
    from sam.core.atomicio import replace_dir

    dest = Path(dest)
    stamp_src = node_modules / ".package-lock.json"
    key = _sha(stamp_src.read_bytes() if stamp_src.exists() else b"", CDN_RE.pattern, LOCAL_FALLBACK,
               json.dumps([VENDOR_FILES, VENDOR_TREES], sort_keys=True))
    owned = vendor_owned(dest)
    try:
        check_vendor_dir(dest)
    except ValueError as exc:
        raise BuildError(str(exc)) from None
    rec = read_record(dest / VENDOR_RECORD, _VENDOR_KIND)
    try:
        fresh = rec is not None and (dest / ".source").read_text() == key and all((dest / f).exists() for f in rec)
    except OSError:
        fresh = False
    if fresh:
        return dest
    for rel in list(VENDOR_FILES.values()) + [src for src, _ in VENDOR_TREES.values()]:
        if not (node_modules / rel).exists():
            raise BuildError(f"{node_modules / rel} is missing: run `npm ci` (make node) to install the pinned "
                             f"JavaScript from package-lock.json")
    patched = 0
    try:
        with replace_dir(dest, owned, "vendor folder", _VENDOR_WHAT) as stage:
            stage = Path(stage)
            for d, s in VENDOR_FILES.items():
                shutil.copy2(node_modules / s, stage / d)
            for d, (s, patterns) in VENDOR_TREES.items():
                src = node_modules / s
                for pat in patterns:
                    for p in sorted(src.glob(pat)):
                        target = stage / d / p.relative_to(src)
                        target.parent.mkdir(parents=True, exist_ok=True)
                        if p.is_dir():
                            shutil.copytree(p, target, dirs_exist_ok=True)
                        else:
                            shutil.copy2(p, target)
            for p in stage.rglob("*"):
                if p.is_file() and p.suffix in (".js", ".css", ".html", ".json"):
                    patched += _patch_cdn(p)
            write_text(stage / ".source", key)
            write_record(stage / VENDOR_RECORD, _VENDOR_KIND, files_in(stage) | {VENDOR_RECORD})
    except ValueError as exc:  # a foreign file appeared meanwhile
        raise BuildError(str(exc)) from None
    where = dest.relative_to(REPO_ROOT) if dest.is_relative_to(REPO_ROOT) else dest
    log(f"vendored MathJax, require.js and the ipywidgets HTML manager into {where} "
        f"({patched} CDN fall-back addresses made local)")
    return dest


# -- HTML --------------------------------------------------------------------
def html_inputs_hash(repo: Path = REPO_ROOT) -> str:
    """Hash of every file the Sphinx build reads."""
    files = [repo / "_config.yml", repo / "_toc.yml", repo / "package-lock.json", repo / "requirements.txt",
             repo / "book" / "chapters.yml", repo / "sam" / "book" / "build" / "bookbuild.py"]
    book = repo / "book"
    files += sorted(book.glob("*.md"))
    gen = book / "generated"
    files += sorted(p for p in gen.glob("*") if p.suffix in (".ipynb", ".md", ".png", ".json") and p.is_file())
    static = book / "_static"
    files += sorted(p for p in static.rglob("*") if p.is_file())
    parts = []
    for p in files:
        if p.exists():
            parts += [str(p.relative_to(repo)), p.read_bytes()]
    return _sha(*parts)


#: What the HTML build writes under ``_build`` (its record lists the files there: :func:`html_owned`).
HTML_SUBS = ("html", ".doctrees", "jupyter_execute")
HTML_RECORD = ".sam-html-build.json"
_HTML_KIND = "sam-html-build"


def html_owned(build: Path):
    """The files under ``build``'s :data:`HTML_SUBS` the last HTML build wrote (relative to ``build``), or
    ``None`` when it left no record; a build of before the record (its ``.sam-html-inputs`` stamp) counts
    as the build's for those folders."""
    rec = read_record(Path(build) / HTML_RECORD, _HTML_KIND)
    if rec is not None:
        return rec
    if (Path(build) / ".sam-html-inputs").is_file():
        return files_in(build, HTML_SUBS)
    return None


def check_html_build(build: Path | None = None) -> None:
    """Refuse (``ValueError``, one line) before any work when ``build``'s HTML folders (default
    :data:`BUILD_DIR`) hold a file the HTML build did not write (or it is not a folder), so that no
    notebook runs for a build that would stop."""
    build = Path(build or BUILD_DIR)
    if build.is_symlink() or (build.exists() and not build.is_dir()):
        raise ValueError(f"HTML build folder {build}: is not a folder (a link or a file); move it away")
    check_owned(build, HTML_SUBS, html_owned(build), "HTML build folder", "the HTML build")


def build_html(repo: Path = REPO_ROOT, log=print, force: bool = False) -> bool:
    """``jupyter-book build . -W --keep-going`` from clean ``_build`` folders (:data:`HTML_SUBS`).

    Skipped (returns False) when the inputs did not change since the last
    successful build. Raises :class:`BuildError` on failure.
    """
    build = repo / "_build"
    stamp = build / ".sam-html-inputs"
    key = html_inputs_hash(repo)
    if not force and stamp.exists() and stamp.read_text() == key and (build / "html" / "index.html").exists():
        log("HTML up to date (no input changed since the last successful build): jupyter-book build skipped")
        return False
    # only what the last HTML build wrote is deleted (its record): the drift report, the PDF or a
    # user's file under _build stay, and a build folder holding a file of someone else's is refused
    try:
        if build.is_symlink() or (build.exists() and not build.is_dir()):
            raise ValueError(f"HTML build folder {build}: is not a folder (a link or a file); move it away")
        clear_owned(build, HTML_SUBS, html_owned(build), "HTML build folder", "the HTML build")
    except ValueError as exc:
        raise BuildError(str(exc)) from None
    if stamp.is_file() and not stamp.is_symlink():
        stamp.unlink()
    build.mkdir(exist_ok=True)
    exe = Path(sys.executable).parent / "jupyter-book"
    cmd = [str(exe) if exe.exists() else "jupyter-book", "build", ".", "-W", "--keep-going"]
    log("$ " + " ".join(["jupyter-book", *cmd[1:]]) + "   (clean " + ", ".join(f"_build/{s}" for s in HTML_SUBS) + ")")
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=repo, capture_output=True, text=True)
    finally:  # even after a failure or Ctrl-C: what jupyter-book wrote there is the build's, for the next one
        write_record(build / HTML_RECORD, _HTML_KIND, files_in(build, HTML_SUBS))
    dt = time.perf_counter() - t0
    out = proc.stdout + proc.stderr
    warnings = [ln for ln in out.splitlines() if "WARNING" in ln or "ERROR" in ln]
    if proc.returncode != 0 or not (build / "html" / "index.html").exists():
        tail = "\n".join(warnings[-40:]) or "\n".join(out.splitlines()[-40:])
        raise BuildError(f"jupyter-book build failed (exit {proc.returncode}) after {dt:.1f} s:\n{tail}")
    saved = lighten_html(build / "html")
    write_text(stamp, key)
    log(f"HTML built in {dt:.1f} s: {(build / 'html' / 'index.html').relative_to(repo)} "
        f"({saved['maps']} source maps removed, {saved['images']} images stripped from the notebook downloads: "
        f"{saved['bytes'] / 1e6:.1f} MB lighter)")
    return True


#: A line of a shipped script or style sheet that is only a source-map comment (code that
#: merely mentions one, in a string, is left alone).
SOURCE_MAP_RE = re.compile(r"\n?^[ \t]*(?://# sourceMappingURL=\S*|/\*# sourceMappingURL=\S*?[ \t]*\*/)[ \t]*$", re.M)
#: Output types whose data the downloadable notebook copies do without (the book's page shows each
#: one as an image file of ``_images/``; re-executing the notebook draws it again).
STRIPPED_MIME = re.compile(r"^(?:application/papermill\.record/)?image/")
#: What a stripped image output says instead, in its ``text/plain``.
STRIPPED_NOTE = "[figure not included in this download: it is shown on the book's page; executing the notebook draws it]"


def strip_notebook_images(nb: dict) -> int:
    """Remove the image data of every output of ``nb`` (in place); returns how many were removed.

    Each output that carried an image keeps (or gets) a ``text/plain`` that says where the
    figure is; the notebook's metadata records the count under ``sam.images_stripped``.
    """
    n = 0
    for cell in nb.get("cells", []):
        for out in cell.get("outputs", []) or []:
            data = out.get("data")
            if not isinstance(data, dict):
                continue
            images = [k for k in data if STRIPPED_MIME.match(k)]
            if not images:
                continue
            n += len(images)
            for k in images:
                del data[k]
                out.get("metadata", {}).pop(k, None)
            plain = "text/plain" if not any(k.startswith("application/papermill.record/") for k in images) \
                else "application/papermill.record/text/plain"
            data[plain] = STRIPPED_NOTE
    if n:
        nb.setdefault("metadata", {}).setdefault("sam", {})["images_stripped"] = n
    return n


def lighten_html(html_dir: Path) -> dict:
    """What the built book ships without: its JavaScript and CSS source maps (``*.map`` and the
    comments pointing to them) and the embedded images of the downloadable notebook copies
    (``_sources/**/*.ipynb``, :func:`strip_notebook_images`). The pages themselves are not touched.

    Returns ``{"maps", "images", "bytes"}``: files removed, images stripped, bytes saved.
    """
    html_dir = Path(html_dir)
    before = sum(p.stat().st_size for p in html_dir.rglob("*") if p.is_file())
    maps = 0
    for p in sorted(html_dir.rglob("*.map")):
        p.unlink()
        maps += 1
    for p in sorted(html_dir.rglob("*")):
        if p.is_file() and p.suffix in (".js", ".css"):
            text = p.read_text(encoding="utf-8", errors="surrogateescape")
            new = SOURCE_MAP_RE.sub("", text)
            if new != text:
                write_bytes(p, new.encode("utf-8", errors="surrogateescape"))
    images = 0
    for p in sorted((html_dir / "_sources").rglob("*.ipynb")):
        nb = json.loads(p.read_text(encoding="utf-8"))
        n = strip_notebook_images(nb)
        if n:
            write_text(p, json.dumps(nb, indent=1, ensure_ascii=False) + "\n")
            images += n
    after = sum(p.stat().st_size for p in html_dir.rglob("*") if p.is_file())
    return {"maps": maps, "images": images, "bytes": before - after}


# -- command line ------------------------------------------------------------
def _parser(prog: str = "python -m sam book build") -> argparse.ArgumentParser:
    from sam.core.argparsing import Parser  # one-line errors, exit status 2

    p = Parser(prog=prog, description=__doc__.split("\n")[0],
               formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", action="append", metavar="ID", help="execute only this notebook (repeatable)")
    p.add_argument("--catalogue", type=Path, help="figure catalogue (default book/figures.yml)")
    p.add_argument("--outdir", type=Path, help="output directory (default book/generated)")
    p.add_argument("--no-html", action="store_true", help="do not build the HTML")
    p.add_argument("--no-chapters", action="store_true", help="execute only the figure notebooks")
    p.add_argument("--jobs", type=int, default=2, help="notebooks executed in parallel (>= 1, default 2)")
    p.add_argument("--force", action="store_true", help="execute every notebook regardless of hashes")
    p.add_argument("--rebuild-html", action="store_true",
                   help="rebuild the HTML from a clean _build even if its inputs did not change")
    p.add_argument("--write-toc", action="store_true", help="write _toc.yml from the catalogue and exit")
    return p


def _check_catalogue_option(path) -> Path:
    """``--catalogue``, resolved: a regular file (not a folder, a device or a FIFO, whose reading would
    block) that loads as a catalogue; else ``ValueError`` naming ``--catalogue``, before any work."""
    import stat

    from sam.book.catalogue import load_catalogue
    from sam.core.paths import check_path_names

    check_path_names(path, "--catalogue")
    try:
        st = Path(path).stat()
    except OSError as exc:
        raise ValueError(f"--catalogue {path}: {exc.strerror.lower() if exc.strerror else exc}") from None
    if not stat.S_ISREG(st.st_mode):
        what = "a directory" if stat.S_ISDIR(st.st_mode) else "not a regular file"
        raise ValueError(f"--catalogue {path}: {what}; give the catalogue's YAML file")
    try:
        load_catalogue(Path(path).resolve())
    except ValueError as exc:
        raise ValueError(f"--catalogue: {' '.join(str(exc).split())}") from None
    return Path(path).resolve()


def _write_if_changed(path: Path, text: str) -> bool:
    if path.exists() and path.read_text(encoding="utf-8") == text:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text(path, text)
    return True


def main(argv=None, prog: str = "python -m sam book build") -> int:
    """``python -m sam book build``: execute the chapter templates whose inputs changed and build the HTML."""
    args = _parser(prog).parse_args(argv)
    t_start = time.perf_counter()
    try:
        if args.jobs < 1:
            raise ValueError(f"--jobs must be >= 1 (got {args.jobs})")
        from sam.analysis.sweeps.execute import MAX_WORKERS_PER_CPU

        cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
        if args.jobs > MAX_WORKERS_PER_CPU * cpus:  # each job is a kernel: 100,000 of them would never end well
            raise ValueError(f"--jobs must be in [1, {MAX_WORKERS_PER_CPU * cpus}] (got {args.jobs}): at most "
                             f"{MAX_WORKERS_PER_CPU} kernels per CPU, and {cpus} CPUs are available")
        from sam.core.paths import check_path_names

        catalogue = None
        if args.catalogue is not None:
            catalogue = _check_catalogue_option(args.catalogue)
        outdir = (args.outdir or DEFAULT_OUTDIR).resolve()
        if args.outdir is not None:
            from sam.core.atomicio import check_output_dir

            check_path_names(args.outdir, "--outdir")
            check_outdir(args.outdir)  # not in notebooks/, sam/, tests/ or the baselines
            check_output_dir(args.outdir, "--outdir", create=False)  # a file, or under a file
            check_build_folder(args.outdir)  # a user's folder: its files are never overwritten by name
        check_unlocked(outdir, option="--outdir", what="book build")  # another build writing there: say who
        if args.write_toc:
            changed = _write_if_changed(TOC_PATH, toc_yaml(catalogue))
            print(f"{TOC_PATH.name} {'written' if changed else 'unchanged'}")
            return 0
        load_structure()  # book/chapters.yml: a duplicate or unknown name is refused before any work
        jobs = plan(catalogue, outdir, chapters=not args.no_chapters)
        if args.only:
            known = {j.name for j in jobs} | set(FINAL)
            unknown = sorted(set(args.only) - known)
            if unknown:
                raise ValueError(f"--only: unknown notebook(s) {unknown}; known: {sorted(known)}")
            jobs = [j for j in jobs if j.name in args.only]
        if not (args.no_html or args.only or outdir != DEFAULT_OUTDIR.resolve()):  # the folders the HTML writes
            check_vendor_dir()
            check_html_build()
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    created = not outdir.exists()
    try:
        from sam.core.atomicio import check_output_dir

        check_output_dir(outdir, "--outdir")  # creates it; refuses /proc/..., read-only, ...
        lock = folder_lock(outdir, option="--outdir", what="book build")  # one build per folder at a time
    except ValueError as exc:
        if created and outdir.is_dir() and not any(outdir.iterdir()):
            outdir.rmdir()  # refused: no empty folder of ours left behind
        print(f"error: {exc}", file=sys.stderr)
        return 2
    import signal

    def _interrupted(signum, frame):
        raise BuildInterrupted(signum)

    previous = {sig: signal.signal(sig, _interrupted) for sig in (signal.SIGTERM, signal.SIGHUP, signal.SIGINT)}
    try:
        return _build_locked(args, outdir, catalogue, jobs, t_start)
    except KeyboardInterrupt as exc:  # Ctrl-C, SIGTERM, SIGHUP: the running notebooks were stopped (run_jobs)
        signum = getattr(exc, "signum", signal.SIGINT)
        for sig in previous:  # a second signal while we clean up ends the process at once
            signal.signal(sig, signal.SIG_DFL)
        print(f"interrupted ({signal.Signals(signum).name}): the running notebooks were stopped, none is left "
              f"half-written under its name in {outdir}; run the build again to finish", file=sys.stderr)
        return 128 + int(signum)
    finally:
        lock.release()
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _build_locked(args, outdir, catalogue, jobs, t_start) -> int:
    """The build, once :func:`main` holds the lock of ``outdir`` (:mod:`sam.core.dirlock`)."""
    if not args.only and not args.no_chapters:
        _prune(outdir, {j.name for j in jobs} | set(FINAL))
    html = not (args.no_html or args.only or outdir != DEFAULT_OUTDIR.resolve())
    with_final = not args.no_chapters and (not args.only or any(n in FINAL for n in args.only))
    n_final = sum((NOTEBOOKS / f"{n}.ipynb").exists() for n in FINAL) if with_final else 0
    env = {"SAM_BOOK_OUTDIR": str(outdir), "SAM_CATALOGUE": str(catalogue or CATALOGUE_PATH)}
    total = len(jobs) + n_final
    counter = [0]
    executed = []
    try:
        executed += run_jobs(jobs, outdir, n_jobs=args.jobs, force=args.force, env=env, counter=counter,
                             total=total)
        if with_final:
            executed += run_jobs(final_jobs(outdir), outdir, n_jobs=1, force=args.force, env=env,
                                 counter=counter, total=total)
        print(f"notebooks: {len(executed)} executed, {total - len(executed)} skipped (unchanged)")
        if html:
            _write_if_changed(outdir / "gallery.md", gallery_markdown(catalogue, outdir))
            # the chapters this build executed (or found up to date): a
            # template that appeared while it ran waits for the next build
            present = {j.name for j in jobs if j.kind == "chapter" and j.output.exists()}
            present |= {n for n in FINAL if (outdir / f"{n}.ipynb").exists() and (NOTEBOOKS / f"{n}.ipynb").exists()}
            if _write_if_changed(TOC_PATH, toc_yaml(catalogue, chapters=present)):
                print(f"note: {TOC_PATH.name} was out of date and has been regenerated: commit it")
            vendor_assets()
            build_html(force=args.force or args.rebuild_html)
    except BuildError as exc:
        print(f"\nBUILD FAILED: {exc}", file=sys.stderr)
        print(f"total time {time.perf_counter() - t_start:.1f} s", file=sys.stderr)
        return 1
    print(f"total time {time.perf_counter() - t_start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
