"""A Sphinx extension: every page's text writes a quantity one way, whichever door it came in by.

A page's words come from the notebook's Markdown, from values pasted into it, from tables and sentences the
package writes, from the ledger: a number and its unit were held together by a no-break space in some of them and
not in others (a phone's line ended on "80" and began the next with "s"), and a percentage was "1 %" on one page
and "18.3%" on another. Two transforms apply the book's one rule (:func:`units_glued`: the unit held to its
number, the percentage against it, an equals sign before a number held to both sides outside table cells) to every
text of every page: one at reading time (:class:`GlueTitles`, so that the navigation's titles have it) and one after
the pasted values are in place (:class:`GlueUnits`), also across the seam of a pasted number and the unit typed
after it (``{glue:text}`t:g` s``). Code, maths and raw HTML are left as they are: what a program prints is quoted
as it prints it; the explorer's widget HTML writes its own no-break spaces.

Registered in ``_config.yml`` (``sphinx: config: extensions``).
"""

from __future__ import annotations

import re

from docutils import nodes
from sphinx.transforms import SphinxTransform
from sphinx.transforms.post_transforms import SphinxPostTransform

__all__ = ["UNITS", "units_glued", "glued_at_seam", "glue_document", "GlueTitles", "GlueUnits", "setup"]

#: The units the book writes after a number: s⁻¹ (a Lyapunov exponent), m/s², m/s, mm, cm, ms, kg, g, m, s, J, rad;
#: a unit is a whole word ("80 steps", "3 mmol" keep their spaces).
UNITS = r"(?:s\u207b\u00b9|m/s\u00b2|m/s|mm|cm|ms|kg|g|m|s|J|rad)(?![\w\u207b\u00b2/])"
#: An equals sign before a number ("t = 79.999", "θ = +90°"): held to both sides, so a line never ends on "=" or
#: starts with it.
_EQUALS = re.compile(r" = (?=[\u2212+-]?\d)")
#: A number's unit after a plain space: the space becomes a no-break space (U+00A0).
_NUMBER_UNIT = re.compile(r"(?<=\d) (?=" + UNITS + ")")
#: A percentage after a space ("1 %", "1\u00a0%"): the book writes the number against its sign, as Python's
#: ``{:%}`` and :func:`sam.book.pages.report.signed_percent` do and as its sources do ("known to about 1%").
_SPACED_PERCENT = re.compile(r"(?<=\d)[ \u00a0]%")
#: Text that begins with a percentage or a unit after a space: glued to a number that ends the text before it.
_LEADING_PERCENT = re.compile(r"^[ \u00a0](?=%)")
_LEADING_UNIT = re.compile(r"^ (?=" + UNITS + ")")


def units_glued(text: str, equals: bool = True) -> str:
    """``text`` (prose, no maths or code) with each number held to its unit by a no-break space, and each percentage
    written against its number; with ``equals``, an equals sign before a number held to both its sides (not in a
    table's cell, whose column would widen: the fit test found two tables 2 and 7 px too wide).

    >>> units_glued("after 80 s, 0.281 s⁻¹, 1.5 m/s, 3 steps, 2 % and 3\u00a0%, t = 1 ms") == (
    ...     "after 80\u00a0s, 0.281\u00a0s⁻¹, 1.5\u00a0m/s, 3 steps, 2% and 3%, t\u00a0=\u00a01\u00a0ms")
    True
    """
    text = _SPACED_PERCENT.sub("%", _NUMBER_UNIT.sub("\u00a0", text))
    return _EQUALS.sub("\u00a0=\u00a0", text) if equals else text


#: Where words are a program's, not the book's: code, literal blocks (a cell's printed output), raw HTML.
_VERBATIM = (nodes.literal, nodes.FixedTextElement, nodes.raw, nodes.comment)


def glued_at_seam(before: str, text: str, equals: bool = True) -> str:
    """``text`` written by the book's rule, its leading unit held to the number that ``before`` (the text before it
    on the page) ends with.

    >>> glued_at_seam("up to 80", " s, then 2 %") == "\\u00a0s, then 2%"
    True
    >>> glued_at_seam("in", " s")
    ' s'
    """
    text = units_glued(text, equals)
    if before[-1:].isdigit():
        text = _LEADING_UNIT.sub("\u00a0", _LEADING_PERCENT.sub("", text))
    return text


def _inside(node: nodes.Node, kinds) -> bool:
    """Whether an ancestor of ``node`` is one of ``kinds``."""
    parent = node.parent
    while parent is not None:
        if isinstance(parent, kinds):
            return True
        parent = parent.parent
    return False


def glue_document(document: nodes.document) -> None:
    """Apply :func:`glued_at_seam` to each text of ``document``, in reading order."""
    before = ""
    for node in list(document.findall(nodes.Text)):
        text = str(node)
        if _inside(node, _VERBATIM):
            before = ""
            continue
        if isinstance(node.parent, nodes.math):
            before = text  # a formula ending in a number ("$t_{\\max} = 80$") holds the unit after it
            continue
        new = glued_at_seam(before, text, equals=not _inside(node, nodes.entry))
        if new != text:
            node.parent.replace(node, nodes.Text(new))
        before = text


class GlueTitles(SphinxTransform):
    """At reading time, before the page's title is taken for the navigation (the sidebar gave "tₘₐₓ = 20 / s")."""

    default_priority = 900

    def apply(self, **kwargs) -> None:
        glue_document(self.document)


class GlueUnits(SphinxPostTransform):
    """After the pasted values are in place (a value pasted from another page comes in a post-transform)."""

    default_priority = 900

    def run(self, **kwargs) -> None:
        glue_document(self.document)


def setup(app):
    app.add_transform(GlueTitles)
    app.add_post_transform(GlueUnits)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
