"""The build's plan: one :class:`Job` per notebook (the figure pages, the chapters, the final ones), the hash of
each one's inputs, and whether it must run (:func:`needs_run`); the chapters' waves and what each reads and
writes. Executed by :mod:`sam.book.build.execute`; see :mod:`sam.book.build.bookbuild` for the whole build."""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from sam.book.build.manifest import CHAPTERS_PATH, FIGURE, Manifest, load_manifest
from sam.book.catalogue import CATALOGUE_PATH, REPO_ROOT

__all__ = [
    "TEMPLATE",
    "manifest",
    "final_names",
    "chapter_writes",
    "Job",
    "BuildError",
    "common_inputs",
    "code_inputs",
    "figure_jobs",
    "chapter_jobs",
    "chapter_names",
    "final_jobs",
    "plan",
    "needs_run",
    "with_reads",
    "reserved_ids",
    "output_path",
]

NOTEBOOKS = REPO_ROOT / "notebooks"
TEMPLATE = NOTEBOOKS / "trajectory.ipynb"
DEFAULT_OUTDIR = REPO_ROOT / "book" / "generated"
HASHES = ".hashes.json"
PROVENANCE = "provenance.json"


def manifest(notebooks: Path = NOTEBOOKS) -> Manifest:
    """The manifest (:func:`sam.book.build.manifest.load_manifest`) of the repository of ``notebooks``: its
    ``book/chapters.yml``, or the repository's own when it has none (a copy of the templates alone)."""
    path = Path(notebooks).parent / "book" / "chapters.yml"
    if not path.is_file():
        path, notebooks = CHAPTERS_PATH, NOTEBOOKS
    return load_manifest(path, notebooks)


def final_names(notebooks: Path = NOTEBOOKS) -> tuple:
    """The pages that run last and alone (``final: true`` in the manifest): ``provenance``."""
    return manifest(notebooks).final


def chapter_writes(notebooks: Path = NOTEBOOKS) -> dict:
    """``{chapter: files}``: what each chapter of the manifest writes besides its notebook."""
    return {n: p.writes for n, p in manifest(notebooks).pages.items() if p.writes and not p.figures}


def repo_input(rel: str) -> Path:
    """A file of the repository a page reads (``repo:`` of its manifest entry)."""
    return REPO_ROOT / rel


def build_parameters(page, outdir: Path, catalogue=None) -> dict:
    """The papermill parameters the build gives ``page`` (:class:`sam.book.build.manifest.Page`): those of its
    ``parameters`` among ``outdir`` (the output folder, absolute) and ``catalogue`` (the catalogue's path)."""
    values = {"outdir": str(Path(outdir).resolve()), "catalogue": str(catalogue or CATALOGUE_PATH)}
    return {k: values[k] for k in page.parameters}


def _expand(files, entries) -> list:
    """``files`` with each name holding :data:`FIGURE` replaced by one name per catalogue entry."""
    out = []
    for f in files:
        out += [f.replace(FIGURE, e.id) for e in entries] if FIGURE in f else [f]
    return out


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
    #: Files (names in the output folder) the job reads; hashed by :func:`with_reads` when their writers have finished.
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
        raise ValueError(
            f"notebook name {name!r} is not allowed: use 1 to 100 letters, digits, '.', '_' or '-', "
            f"starting with a letter or digit"
        )
    out = Path(outdir)
    path = out / f"{name}{suffix}"
    if path.resolve().parent != out.resolve():
        raise ValueError(f"output {path} of notebook {name!r} would lie outside the output folder {out}")
    return path


def _sha(*chunks) -> str:
    h = hashlib.sha256()
    for c in chunks:
        if isinstance(c, str):
            c = c.encode("utf-8")
        h.update(hashlib.sha256(c).digest())
    return h.hexdigest()


#: Bump when the build changes how a notebook is executed or post-processed
#: (the sources of :data:`BUILD_MODULES` are not part of the hash, so editing the build does
#: not re-execute every notebook).
EXECUTION_VERSION = "2"
#: The build's own modules in ``sam/book/build/`` (the PDF and the citation, which pages import, are not).
BUILD_MODULES = ("bookbuild", "structure", "plan", "execute", "html", "typography")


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
    of the package (``sam/**/*.py``) when an import cannot be resolved. The build's own modules
    (:data:`BUILD_MODULES`) are left out (see :data:`EXECUTION_VERSION`). ``index``: a
    :class:`sam.core.imports.PackageIndex` of ``repo/sam``,
    shared by the notebooks of one plan."""
    from sam.core.imports import PackageIndex, closure_of_sources, sources_hash

    pkg = Path(repo) / "sam"
    index = index if index is not None else PackageIndex(pkg)
    modules = closure_of_sources(_code_cells(template), index)
    from sam.core.paths import PACKAGE

    own = {(Path(__file__).resolve().parent / f"{m}.py").relative_to(PACKAGE) for m in BUILD_MODULES}
    skip = {n for n, f in index.files.items() if f.relative_to(pkg) in own}
    closure = set(index.files if modules is None else modules) - skip
    return _sha("modules", "all" if modules is None else "closure", sources_hash(closure, index))


def _code_index(repo: Path | None = None):
    from sam.core.imports import PackageIndex

    return PackageIndex(Path(REPO_ROOT if repo is None else repo) / "sam")


def _nb_source(path: Path) -> bytes:
    """The notebook's cells' sources, tags and render options (``mystnb:`` metadata, such as an image's alt text,
    which change the page), not outputs, not metadata noise."""
    data = json.loads(path.read_text(encoding="utf-8"))
    cells = []
    for c in data.get("cells", []):
        meta = c.get("metadata", {})
        cell = (c.get("cell_type"), "".join(c.get("source", "")), meta.get("tags", []))
        cells.append((*cell, meta["mystnb"]) if "mystnb" in meta else cell)
    return json.dumps(cells, sort_keys=True).encode("utf-8")


def figure_jobs(catalogue=None, outdir: Path = DEFAULT_OUTDIR, common: str | None = None) -> list[Job]:
    """One job per catalogue entry, in catalogue order."""
    from sam.book.catalogue import load_catalogue

    common = common if common is not None else common_inputs()
    template = _nb_source(TEMPLATE)
    code = code_inputs(TEMPLATE, REPO_ROOT, _code_index())
    m = manifest()
    page = m.figure_page
    # the repository files the template reads (``repo:`` of its entry), as a chapter's: part of every figure's hash
    repo_files = [x for p in map(repo_input, page.repo) for x in (str(p.name), _read_or_missing(p))]
    jobs = []
    for e in load_catalogue(catalogue):
        params = {**e.parameters(), **build_parameters(page, outdir, catalogue), "outdir": "."}
        # the title is the page's
        h = _sha("figure", common, code, template, json.dumps(params, sort_keys=True), e.title, *repo_files)
        jobs.append(
            Job(
                e.id,
                "figure",
                TEMPLATE,
                output_path(outdir, e.id),
                params,
                h,
                title=e.title,
                wave=m.wave(page.name),
                outputs=tuple(_expand(page.writes, [e])),
                reads=tuple(_expand(page.reads, [e])),
            )
        )
    return jobs


def chapter_names(notebooks: Path = NOTEBOOKS) -> list[str]:
    """Chapter templates: ``notebooks/*.ipynb`` minus the figure template and the final pages of the manifest."""
    m = manifest(notebooks)
    skip = {n for n, p in m.pages.items() if p.figures or p.final}
    return sorted(p.stem for p in notebooks.glob("*.ipynb") if p.stem not in skip)


def chapter_jobs(
    catalogue=None, outdir: Path = DEFAULT_OUTDIR, common: str | None = None, notebooks: Path = NOTEBOOKS
) -> list[Job]:
    """One job per chapter template, ordered by wave then name."""
    from sam.book.catalogue import load_catalogue

    common = common if common is not None else common_inputs()
    cat = Path(catalogue or CATALOGUE_PATH).read_bytes()
    entries = None
    m = manifest(notebooks)
    names = sorted(chapter_names(notebooks), key=lambda n: (m.wave(n), n))
    index = _code_index()
    jobs = []
    for name in names:
        page, w = m.page(name), m.wave(name)
        # what earlier pages wrote enters by its content (with_reads, when they have finished), never by their
        # templates: an edit of another page's prose that leaves its outputs as they were re-executes no reader
        repo_files = [x for p in map(repo_input, page.repo) for x in (str(p.name), _read_or_missing(p))]
        code = code_inputs(notebooks / f"{name}.ipynb", REPO_ROOT, index)
        h = _sha("chapter", common, code, cat, _nb_source(notebooks / f"{name}.ipynb"), *repo_files)
        if entries is None and any(FIGURE in f for f in (*page.reads, *page.writes)):
            entries = load_catalogue(catalogue)
        jobs.append(
            Job(
                name,
                "chapter",
                notebooks / f"{name}.ipynb",
                output_path(outdir, name),
                build_parameters(page, outdir, catalogue),
                h,
                wave=w,
                outputs=tuple(_expand(page.writes, entries or [])),
                reads=tuple(_expand(page.reads, entries or [])),
            )
        )
    return jobs


def _read_or_missing(path: Path) -> bytes:
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        return b"\0missing"


def with_reads(job: Job) -> Job:
    """``job`` with the content of every file it reads from the output folder (:attr:`Job.reads`) in its hash.

    Called when every job that writes those files has finished (:func:`sam.book.build.execute.waits_for`).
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


def final_jobs(
    outdir: Path = DEFAULT_OUTDIR, common: str | None = None, notebooks: Path = NOTEBOOKS, catalogue=None
) -> list[Job]:
    """The final pages of the manifest (:func:`final_names`) that exist; hashed after the others ran."""
    common = common if common is not None else common_inputs()
    m = manifest(notebooks)
    FINAL = m.final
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
        jobs.append(
            Job(
                name,
                "final",
                src,
                output_path(outdir, name),
                build_parameters(m.page(name), outdir, catalogue),
                h,
                wave=m.wave(name),
            )
        )
    return jobs


def plan(catalogue=None, outdir: Path = DEFAULT_OUTDIR, chapters: bool = True) -> list[Job]:
    """Figure jobs then chapter jobs (the final ones are planned after these ran).

    Every output path is checked (:func:`output_path`), a figure id may not
    be a chapter's name, and no two jobs write one file (a figure ``x.run`` would write the stored run of the
    figure ``x``), before any notebook runs (``ValueError``).
    """
    common = common_inputs()
    jobs = figure_jobs(catalogue, outdir, common)
    if chapters:
        jobs += chapter_jobs(catalogue, outdir, common)
    reserved = reserved_ids()
    for j in jobs:
        if j.kind == "figure" and j.name in reserved:
            raise ValueError(
                f"figure id {j.name!r} is reserved (a chapter or page of the book writes that name); choose another id"
            )
    writer = {}
    for j in jobs:  # the files as named for this catalogue: a figure id may not make a name another page writes
        for f in j.declared():
            if f in writer:
                raise ValueError(
                    f"{writer[f]!r} and {j.name!r} would both write {f!r} in the output folder (a file has one "
                    "writer); choose another figure id"
                )
            writer[f] = j.name
    return jobs


def reserved_ids() -> frozenset:
    """Names a figure id may not take (:func:`sam.book.catalogue.reserved_ids`, the chapters, the final pages,
    the files the chapters write)."""
    from sam.book.catalogue import reserved_ids as catalogue_reserved

    return (
        catalogue_reserved(NOTEBOOKS)
        | set(chapter_names())
        | set(final_names())
        | {"gallery"}
        | {Path(f).stem for names in chapter_writes().values() for f in names if FIGURE not in f}
    )


def _load_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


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
