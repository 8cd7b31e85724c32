"""Where numba's on-disk cache of ``sam``'s compiled kernels lives.

numba invalidates a cached kernel only when the source file *of the kernel
itself* changes. ``sam``'s kernels inline :func:`sam.model.accel` and the
one RK4 of :mod:`sam.rk4` from other files, so an edit of the equations or of
the step would silently keep running the old machine code. To rule that out, the cache directory is keyed by a hash of
every ``sam/*.py`` source: any edit of the package starts a fresh cache.

The directory is ``$NUMBA_CACHE_DIR/sam-<hash>`` when ``NUMBA_CACHE_DIR`` is
set, else ``sam/__pycache__/numba-<hash>`` (git-ignored). This module must be
imported before any module that defines a cached kernel (``sam/__init__.py``
does it first).
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

__all__ = ["SOURCE_HASH", "CACHE_DIR"]

_PKG = Path(__file__).resolve().parent


def _source_hash() -> str:
    h = hashlib.sha256()
    for path in sorted(_PKG.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


SOURCE_HASH = _source_hash()
_base = os.environ.get("NUMBA_CACHE_DIR")
CACHE_DIR = (
    os.path.join(_base, f"sam-{SOURCE_HASH}") if _base else str(_PKG / "__pycache__" / f"numba-{SOURCE_HASH}")
)
numba.config.CACHE_DIR = CACHE_DIR
