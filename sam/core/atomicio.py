"""Files written whole or not at all, and output paths checked before any work.

Every writer of the package (the command line's figures, CSV and npz, the
book build's notebooks and JSON, the sweeps' chunks, summary and manifest, the
figure artifacts) writes through this module: the data go to a temporary file
*in the same folder* as the destination (so the rename cannot cross file
systems), are flushed and ``fsync``-ed, and the temporary file is renamed over
the destination with :func:`os.replace`, which is atomic on POSIX and Windows.
A reader therefore sees either the old file or the complete new one, never a
half-written file under the final name; an exception or Ctrl-C while writing
removes the temporary file.

Temporary names are ``.<name>.<random>.tmp`` (hidden, and ending in
``.tmp`` so that nothing that globs ``*.csv`` or ``*.ipynb`` picks them up);
:data:`TEMP_GLOB` matches them.

Why not a library: ``atomicwrites`` (the usual choice) was deprecated by its
author and has had no release since 2022; ``safer`` never ``fsync``-s before
the rename and by default buffers the whole file in memory (a 111 MB CSV
twice). The job is a dozen lines, tested in ``tests/test_atomicio.py``.

>>> from sam.core.atomicio import atomic_open
>>> with atomic_open("/tmp/sam-doctest.txt", "w") as fh:
...     _ = fh.write("complete\\n")
"""
from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path

__all__ = [
    "TEMP_GLOB",
    "temp_name",
    "atomic_path",
    "atomic_open",
    "write_bytes",
    "write_text",
    "check_output_file",
    "check_output_dir",
    "check_distinct",
]

#: Glob pattern of the temporary files this module creates.
TEMP_GLOB = ".*.tmp"


def temp_name(path) -> Path:
    """A fresh temporary path next to ``path``: ``<dir>/.<name>.<random>.tmp``."""
    path = Path(path)
    return path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp")


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. Windows cannot open a directory
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover - some file systems refuse
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path; on success, fsync it and rename it to ``path``.

    For writers that take a file name (papermill). The writer must create the
    temporary file; if the block raises (or the file was not created), the
    temporary file is removed and ``path`` is untouched.
    """
    path = Path(path)
    tmp = temp_name(path)
    try:
        yield tmp
        _fsync_file(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)


@contextlib.contextmanager
def atomic_open(path, mode: str = "wb", encoding: str | None = None, newline: str | None = None):
    """Open a temporary file for writing; on success, rename it to ``path``.

    ``mode`` is ``"wb"`` or ``"w"`` (text, ``encoding`` default UTF-8). The
    file object can be given to ``np.savez``, ``np.savetxt``,
    ``Figure.savefig(fh, format=...)`` or written directly.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb' (got {mode!r})")
    if mode == "w" and encoding is None:
        encoding = "utf-8"
    with atomic_path(path) as tmp:
        with open(tmp, "x" + mode[1:], encoding=encoding, newline=newline) as fh:
            yield fh


def write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically. Returns the path."""
    with atomic_open(path, "wb") as fh:
        fh.write(data)
    return Path(path)


def write_text(path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (no newline translation). Returns the path."""
    with atomic_open(path, "w", encoding=encoding, newline="") as fh:
        fh.write(text)
    return Path(path)


# -- checks before any work ---------------------------------------------------
def _probe(folder: Path) -> None:
    """Create and remove a temporary file in ``folder`` (raises OSError if impossible)."""
    tmp = temp_name(folder / "probe")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    os.close(fd)
    os.unlink(tmp)


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def check_output_file(path, option: str) -> Path:
    """Check that a file can be written at ``path``, before any work.

    The folder must exist and accept a new file (a temporary one is created
    and removed), and ``path`` must not be a directory. Raises
    ``ValueError`` naming ``option`` (e.g. ``"--csv"``) otherwise.
    """
    p = Path(path)
    if str(path) == "" or p.name in ("", ".", ".."):
        raise ValueError(f"{option} {str(path)!r}: not a file name")
    if p.is_dir():
        raise ValueError(f"{option} {path}: is a directory, not a file")
    folder = p.parent
    if not folder.exists():
        raise ValueError(f"{option} {path}: the folder {folder} does not exist")
    if not folder.is_dir():
        raise ValueError(f"{option} {path}: {folder} is not a directory")
    try:
        _probe(folder)
    except OSError as exc:
        raise ValueError(f"{option} {path}: cannot write in {folder} ({_reason(exc)})") from None
    return p


def check_output_dir(path, option: str, create: bool = True) -> Path:
    """Check (and with ``create``, make) an output directory, before any work.

    Raises ``ValueError`` naming ``option`` when ``path`` is a file, lies
    under a regular file, cannot be created, or does not accept new files.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"{option} must be a directory path (got {path!r}, a {type(path).__name__})")
    p = Path(path)
    if str(path) == "":
        raise ValueError(f"{option} '': not a directory name")
    if p.exists() and not p.is_dir():
        raise ValueError(f"{option} {path}: exists and is not a directory")
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"{option} {path}: {parent} is a file, not a directory")
            break
    if not create:
        return p
    try:
        p.mkdir(parents=True, exist_ok=True)
        _probe(p)
    except OSError as exc:
        raise ValueError(f"{option} {path}: cannot create or write the directory ({_reason(exc)})") from None
    return p


def check_distinct(paths: dict) -> None:
    """Raise ``ValueError`` when two options name the same file.

    ``paths`` maps an option name (``"-o"``) to a path or ``None``.
    """
    seen = {}
    for option, path in paths.items():
        if path is None:
            continue
        key = os.path.realpath(path)
        if key in seen:
            raise ValueError(f"{seen[key]} and {option} name the same file {path}; give two different files")
        seen[key] = option
