"""The book layer: the report built from the analyses.

The build (:mod:`~sam.book.build.bookbuild`), the figure catalogue, the drift gate, the
artifacts, the ledger of claims, the chapter modules and their figures, the
explorer and the PDF. Imports :mod:`sam.core` and :mod:`sam.analysis`, never the
command line.
"""
