"""Links from one page of the book to another, in the reader's words: the one home of a link's text.

A figure page is linked by its reader title (the catalogue's ``title``: "μ = 21, θ₀ = +90°"), any other page by
its own title (an empty MyST link text, ``[](pulleys.ipynb)``, which Sphinx fills with the page's first
heading), never by its id or file name.
"""

from __future__ import annotations

import functools
from pathlib import Path

__all__ = ["figure_titles", "page_link", "linker", "file_stamp", "NBSP"]

#: The no-break space that :func:`page_link` sets around a title's ``=`` when asked (``nobreak=True``).
NBSP = "\u00a0"


def file_stamp(path) -> tuple:
    """A cache key of the file ``path``: its name, modification time and size (a file edited since is read again)."""
    try:
        st = path.stat()
        return (str(path), st.st_mtime_ns, st.st_size)
    except OSError:
        return (str(path), None, None)


@functools.lru_cache(maxsize=8)
def _catalogue_titles(stamp) -> dict:
    from sam.book.catalogue import load_catalogue

    return {e.id: e.title for e in load_catalogue(stamp[0])}


def figure_titles(entries=None) -> dict:
    """``{figure id: its reader title}`` of ``entries`` (catalogue entries), else of the repository's catalogue."""
    if entries is not None:
        return {e.id: e.title for e in entries}
    from sam.book.catalogue import CATALOGUE_PATH

    return _catalogue_titles(file_stamp(Path(CATALOGUE_PATH)))


def page_link(page: str, titles: dict | None = None, *, nobreak: bool = False) -> str:
    """A Markdown link to the page ``page`` of the book: a figure page by its reader title (``titles``, by default
    the catalogue's), another page by its own title (the empty link text Sphinx fills with the page's heading).
    ``nobreak``: no line break beside a title's ``=`` (a narrow column then breaks "μ = 21, θ₀ = +90°" only after
    its comma)."""
    titles = figure_titles() if titles is None else titles
    text = titles.get(page, "")
    if nobreak:
        text = text.replace(" = ", NBSP + "=" + NBSP)
    return f"[{text}]({page}.ipynb)"


def linker(entries):
    """``link(figure_id)``: :func:`page_link` with the titles of ``entries`` (a catalogue's entries), for the
    tables whose rows link their figure."""
    titles = figure_titles(entries)
    return lambda fid: page_link(fid, titles)
