"""Where the package and its repository are: the one home of the paths found from this file.

A clone of the repository has ``book/``, ``notebooks/`` and ``tests/`` beside
the package ``sam/``; the book layer, the paper's listing and numba's cache key
find them from here.
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["PACKAGE", "REPO_ROOT"]

#: The package folder ``sam/``, all its layers.
PACKAGE = Path(__file__).resolve().parents[1]
#: The repository root, the folder that holds ``sam/``.
REPO_ROOT = PACKAGE.parent
