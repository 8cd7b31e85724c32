"""The argument parser of the package's command lines (``python -m sam``, ``python -m
sam.book.chapters.explorer``, ``python -m sam book build``): one-line errors, negative numbers as values.

It imports nothing from ``sam``, so a module's own small command line can use it
without importing the whole command line :mod:`sam.cli`.
"""
from __future__ import annotations

import argparse
import re

__all__ = ["Parser"]

#: A value that starts with "-" but is a number (also -1e-3, -inf, -nan), so
#: ``--mu -inf`` works like ``--mu=-inf`` (argparse's own pattern knows only
#: ``-1`` and ``-1.5``).
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line (no usage block) and
    that takes negative numbers in any float notation as option values."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")
