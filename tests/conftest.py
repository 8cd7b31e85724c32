"""Fixtures shared by the test modules (issue 23, item 8).

What several modules built for themselves, once:

* :func:`repo_root` -- the tree under test (the folder holding ``pyproject.toml``);
* :func:`catalogue_entries` and :func:`catalogue_entry` -- the committed figure catalogue, loaded and
  validated once per session (``book/figures.yml`` through :func:`sam.book.catalogue.load_catalogue`);
* :func:`trimmed_catalogue` -- a copy of the catalogue holding only the figures a test names (the
  stand-in builds of ``test_drift.py`` and ``test_drift_owned.py``);
* :func:`run_python` -- ``python ARGV`` in a child process with this tree's package first on the path;
* :func:`run_papermill` -- a notebook template of ``notebooks/`` executed by papermill in a child process;
* :func:`cli_error` -- a door's ``main(argv)`` refusing bad input: exit 2, no traceback, its stderr returned.

The ``sam`` imports are inside the fixtures, so that a module moved by a refactoring breaks the tests
that use the fixture, not the collection of the whole suite.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def python(*argv: str, cwd=None, timeout: float = 300, env=None) -> subprocess.CompletedProcess:
    """``python ARGV`` (this interpreter) with ``REPO`` first on ``PYTHONPATH``; output captured as text."""
    base = dict(os.environ if env is None else env)
    base["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH", "")) if p)
    return subprocess.run(
        [sys.executable, *argv], capture_output=True, text=True, cwd=cwd, env=base, timeout=timeout, check=False
    )


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository the tests run in (not the current directory, which a test may change)."""
    return REPO


@pytest.fixture(scope="session")
def catalogue_entries() -> tuple:
    """Every :class:`sam.book.catalogue.FigureEntry` of the committed catalogue, in catalogue order."""
    from sam.book.catalogue import load_catalogue

    return tuple(load_catalogue())


@pytest.fixture(scope="session")
def catalogue_entry(catalogue_entries):
    """``catalogue_entry(figure_id)``: that figure's entry; an unknown id fails naming the known ones."""
    by_id = {e.id: e for e in catalogue_entries}

    def entry(figure_id: str):
        if figure_id not in by_id:
            raise KeyError(f"no figure {figure_id!r} in the catalogue; known: {', '.join(by_id)}")
        return by_id[figure_id]

    return entry


@pytest.fixture(scope="session")
def trimmed_catalogue(tmp_path_factory, catalogue_entries):
    """``trimmed_catalogue(ids)``: path of a copy of ``book/figures.yml`` holding only the figures ``ids``
    (in catalogue order) and everything else of the file unchanged. An unknown id is refused, so that a
    typo cannot leave a test with an empty catalogue that checks nothing."""
    import yaml

    from sam.book.catalogue import CATALOGUE_PATH

    known = {e.id for e in catalogue_entries}

    def trimmed(ids) -> Path:
        ids = tuple(ids)
        unknown = [i for i in ids if i not in known]
        if unknown or not ids:
            raise ValueError(f"trimmed_catalogue: unknown figure ids {unknown}" if unknown else "no figure ids")
        data = yaml.safe_load(CATALOGUE_PATH.read_text(encoding="utf-8"))
        data["figures"] = [f for f in data["figures"] if f["id"] in ids]
        path = tmp_path_factory.mktemp("catalogue") / "figures.yml"
        path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
        return path

    return trimmed


@pytest.fixture(scope="session")
def run_python():
    """``run_python(*argv, cwd=None, timeout=300)``: :func:`python`, a finished ``CompletedProcess``."""
    return python


@pytest.fixture(scope="session")
def run_papermill():
    """``run_papermill(name, out, *args, cwd=None, timeout=600)``: ``notebooks/<name>.ipynb`` executed by
    ``python -m papermill`` into ``out`` with papermill's own ``args`` (``"-p", "mu", "2"``, ...), in
    ``cwd`` (default: the folder of ``out``); returns the finished ``CompletedProcess``."""

    def run(name: str, out, *args: str, cwd=None, timeout: float = 600) -> subprocess.CompletedProcess:
        template = REPO / "notebooks" / f"{name}.ipynb"
        if not template.is_file():
            raise FileNotFoundError(f"no notebook template {template}")
        out = Path(out)
        cwd = Path(cwd) if cwd is not None else out.parent
        return python("-m", "papermill", str(template), str(out), *args, "--cwd", str(cwd), cwd=cwd, timeout=timeout)

    return run


@pytest.fixture
def cli_error(capsys):
    """``cli_error(main, argv)``: ``main(argv)`` must exit 2 without a traceback; returns what it wrote to stderr."""

    def run(main, argv) -> str:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err, err
        return err

    return run
