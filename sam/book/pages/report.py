"""What every chapter shares: the check of a template's parameters, prose, tables and numbers.

A figure page's numbers are :mod:`sam.book.chapters.trajectory` (the figure template's module).

Every chapter: :func:`check_parameters` (its template's parameters, first), :func:`say` (prose),
:func:`markdown_table` and
:func:`show_table` (tables), :func:`fmt` (numbers), :func:`png_image` (a
figure drawn once). The provenance and conclusions pages:
:func:`package_versions`, :func:`npm_versions`, :func:`git_state`,
:func:`execution_rows`, :func:`load_reports`, :func:`outcome_rows`,
:func:`group_summary`.
"""

from __future__ import annotations

import math
import re

from sam.book.pages import numberformat as NF
from sam.core import runspec

__all__ = [
    "check_parameters",
    "markdown_table",
    "say",
    "markdown_values",
    "show_table",
    "display_figures",
    "fmt",
    "length",
    "counted",
    "LENGTH_DECIMALS",
    "signed_percent",
    "report_path",
    "png_image",
    "package_versions",
    "all_package_versions",
    "npm_versions",
    "git_state",
    "execution_rows",
    "load_reports",
    "outcome_rows",
    "group_summary",
    "verdict_counts",
]


#: Names an IPython kernel puts in a notebook's namespace itself: not parameters.
_KERNEL_NAMES = frozenset({"In", "Out", "get_ipython", "exit", "quit", "open"})
#: The types of the values papermill injects (``-p``: numbers, text, booleans; ``-y``: also lists,
#: mappings and null): a global of another type (a module, a function, a path) is not a parameter.
_INJECTED_TYPES = (bool, int, float, str, list, dict, type(None))


def check_parameters(namespace) -> dict:
    """The one check of every notebook template's parameters, called first in its first code cell
    as ``check_parameters(globals())``; returns ``{name: value}`` of the declared parameters.

    The declared parameters are the annotated names of the template's ``parameters`` cell
    (``mu: float = 0.9``: ``namespace["__annotations__"]``); papermill's injected-parameters cell
    (after it, or first in a template without one) assigns plain names. So:

    * a parameter the template does not declare (``papermill ... -p mu_typo 3.3``, which papermill
      itself only warns about and then runs the defaults) raises ``ValueError`` naming it and the
      declared ones;
    * a parameter declared ``float`` or ``int`` must be a number, a boolean and a string refused
      (:func:`sam.core.runspec.check_number`: the API's and the catalogue's check); one declared
      ``list`` must be a list. The ranges are the template's own checks, after this one.

    In a kernel it also sets one-line tracebacks (IPython's ``Minimal`` mode), so the refusal, and any
    later error of the template, is one line naming what is wrong rather than a stack of library frames.

    Raises ``ValueError`` (one line) naming the parameter.
    """
    try:
        from IPython import get_ipython

        shell = get_ipython()
    except ImportError:  # pragma: no cover - IPython is a pinned dependency
        shell = None
    if shell is not None and hasattr(shell, "InteractiveTB"):
        shell.InteractiveTB.set_mode("Minimal")
    declared = dict(namespace.get("__annotations__") or {})
    unknown = sorted(
        n
        for n, v in namespace.items()
        if not n.startswith("_") and n not in _KERNEL_NAMES and n not in declared and isinstance(v, _INJECTED_TYPES)
    )
    if unknown:
        allowed = ", ".join(declared) if declared else "none (this template takes no parameters)"
        raise ValueError(
            f"unknown parameter{'s' if len(unknown) > 1 else ''} {', '.join(unknown)}: "
            f"not declared by this template's parameters cell; declared: {allowed}"
        )
    values = {}
    for name, kind in declared.items():
        if name not in namespace:
            continue
        value = values[name] = namespace[name]
        if kind in (float, int, "float", "int"):
            try:
                runspec.check_number(name, value)
            except ValueError as exc:
                raise ValueError(f"{exc}; e.g. papermill ... -p {name} 2") from None
        elif kind in (list, "list") and not isinstance(value, list):
            raise ValueError(
                f"{name} must be a list (got {value!r}, a {type(value).__name__}); "
                f"e.g. papermill ... -y '{name}: [1, 2]'"
            )
    return values


_G_SPEC = re.compile(r"\.?(\d*)g")


def fmt(x, spec: str = ".4g") -> str:
    """``format(x, spec)``, or ``"n/a"`` for ``None`` and a non-finite float: the chapters' one number formatter.

    A float with a ``g`` spec (``".4g"``, ``"g"``) is written by the book's one rule
    (:func:`sam.book.pages.numberformat.etext`: that many significant digits, a power of ten only below
    ``10^{-3}`` or from ``10^6``, zero as ``0``, never ``-0``), as e-notation text that the page typesets.

    >>> fmt(3.266666667, ".6g"), fmt(-0.0), fmt(1.8e-14, ".2g"), fmt(3)
    ('3.26667', '0', '1.8e-14', '3')
    """
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    g = _G_SPEC.fullmatch(spec)
    if g and isinstance(x, float):
        return NF.etext(x, int(g.group(1) or 6) or 1)
    return format(x, spec)


#: Decimals of a radius wherever the book prints one (in m, or in units of r0: the figures start at r0 = 1 m):
#: 0.1 mm, the resolution at which "the radius never exceeds r0" is read (one figure exceeds r0 by half a millimetre).
LENGTH_DECIMALS = 4


def length(x) -> str:
    """A radius (m, or in units of $r_0$) as the book prints it: :data:`LENGTH_DECIMALS` decimals; ``"n/a"`` for
    ``None`` and a non-finite value (:func:`fmt`). Every page prints a radius through this one rule, so that one
    quantity reads the same on every page.

    >>> length(1.000512), length(0.0105874), length(None)
    ('1.0005', '0.0106', 'n/a')
    """
    return fmt(None if x is None else float(x), f".{LENGTH_DECIMALS}f")


def counted(n: int, one: str, many: str | None = None) -> str:
    """``n`` and its noun, singular for one (``many`` defaults to ``one + "s"``): the book never prints "1 orbits".

    >>> counted(1, "orbit"), counted(3, "orbit"), counted(1, "fixed point"), counted(2, "is", "are")
    ('1 orbit', '3 orbits', '1 fixed point', '2 are')
    """
    return f"{n} {one if n == 1 else (many or one + 's')}"


def signed_percent(x: float, decimals: int = 1) -> str:
    """``x`` as a signed percentage (``+2.5%``) with at least ``decimals`` decimals, and more when fewer would
    print a signed zero: ``-0.0004`` is ``-0.04%``, never ``-0.0%``; an exact zero is ``0%``.

    >>> signed_percent(0.025), signed_percent(-0.0004), signed_percent(0.0)
    ('+2.5%', '-0.04%', '0%')
    """
    if x == 0:
        return "0%"
    for d in range(decimals, decimals + 10):
        text = format(x, f"+.{d}%")
        if any(c in "123456789" for c in text):
            return text
    return text


#: A number with hyphens (a date 2026-12-24, a range 24-25), standing alone: the browser may break a line at its
#: hyphen, which splits the number in a narrow cell; a table writes those hyphens as non-breaking (U+2011). Digits
#: that end a name or an anchor (``paper-nice-4-177``) are not a number and keep theirs; e-notation (2.0e-08) is
#: left to :func:`typeset_numbers`, which writes it as a power of ten.
_NUMBER_HYPHEN = re.compile(r"(?<![\w.\-/#<])\d+(?:-\d+)+")


def markdown_table(headers, rows) -> str:
    """A Markdown (GFM) table; cells are formatted with ``str`` and ``|`` escaped."""

    def cell(x):
        return str(x).replace("|", "\\|").replace("\n", " ")

    lines = ["| " + " | ".join(cell(h) for h in headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


# -- provenance ----------------------------------------------------------------
def report_path(figure_id: str, outdir):
    """``<outdir>/<figure_id>.json``, the path :func:`write_report` writes."""
    from pathlib import Path

    from sam.book.gate.artifacts import artifact_paths

    artifact_paths(figure_id, outdir)  # validates the id
    return Path(outdir) / f"{figure_id}.json"


#: Python distributions listed first on the provenance page.
KEY_PACKAGES = (
    "numpy",
    "scipy",
    "numba",
    "llvmlite",
    "matplotlib",
    "sympy",
    "PyYAML",
    "papermill",
    "nbclient",
    "ipykernel",
    "ipywidgets",
    "jupyter-book",
    "myst-nb",
    "Sphinx",
    "sphinx-book-theme",
)
#: npm packages whose files the book serves (package.json).
KEY_NPM = ("mathjax", "requirejs", "@jupyter-widgets/html-manager")


def package_versions(names=KEY_PACKAGES) -> list[tuple[str, str]]:
    """``(name, installed version)`` for each distribution (``"not installed"`` if absent)."""
    from importlib import metadata

    rows = []
    for n in names:
        try:
            rows.append((n, metadata.version(n)))
        except metadata.PackageNotFoundError:
            rows.append((n, "not installed"))
    return rows


def all_package_versions() -> list[tuple[str, str]]:
    """Every installed distribution, sorted by lower-case name."""
    from importlib import metadata

    seen = {}
    for d in metadata.distributions():
        name = d.metadata["Name"]
        if name:
            seen.setdefault(name.lower(), (name, d.version))
    return [seen[k] for k in sorted(seen)]


def npm_versions(lock_path, names=KEY_NPM) -> list[tuple[str, str]]:
    """Versions of npm packages recorded in ``package-lock.json`` (lockfile v2/v3)."""
    import json
    from pathlib import Path

    data = json.loads(Path(lock_path).read_text(encoding="utf-8"))
    pkgs = data.get("packages", {})
    return [(n, pkgs.get(f"node_modules/{n}", {}).get("version", "not in lock file")) for n in names]


def git_state(repo) -> dict:
    """``{"commit", "dirty"}`` of the checkout at ``repo`` (``"unknown"`` without git).

    ``dirty`` lists tracked files with uncommitted changes (build outputs are
    git-ignored, so they do not count).
    """
    import subprocess

    def run(*cmd):
        try:
            out = subprocess.run(["git", *cmd], cwd=repo, capture_output=True, text=True, timeout=10)
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout if out.returncode == 0 else None

    commit = (run("rev-parse", "HEAD") or "unknown").strip()
    status = run("status", "--porcelain", "--untracked-files=no") or ""
    dirty = sorted(line[3:] for line in status.splitlines() if line.strip())
    return {"commit": commit, "dirty": dirty}


def execution_rows(provenance: dict) -> list[tuple]:
    """Rows ``(notebook, kind, seconds, executed_at)`` from ``provenance.json``,
    figures first then chapters, in the order they were recorded."""
    nbs = provenance.get("notebooks", {})
    order = {"figure": 0, "chapter": 1, "final": 2}
    items = sorted(nbs.items(), key=lambda kv: (order.get(kv[1].get("kind"), 3), kv[1].get("executed_at", ""), kv[0]))
    return [
        (name, v.get("kind", "?"), float(v.get("seconds", math.nan)), v.get("executed_at", "?")) for name, v in items
    ]


# -- conclusions ---------------------------------------------------------------
def load_reports(outdir, entries) -> dict:
    """``{figure_id: report dict}`` read from ``<outdir>/<id>.json`` for each entry.

    Raises ``FileNotFoundError`` naming the first missing report (the figure
    notebooks must run before the chapters that summarise them).
    """
    import json

    out = {}
    for e in entries:
        path = report_path(e.id, outdir)
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: execute the figure notebook {e.id!r} first")
        out[e.id] = json.loads(path.read_text(encoding="utf-8"))["report"]
    return out


def outcome_rows(entries, reports: dict) -> list[dict]:
    """Per figure: id, group, RK4 and DOP853 outcome, whether they match, the
    agreement time as a fraction of the time reached, bound respected."""
    rows = []
    for e in entries:
        rep = reports[e.id]
        span = rep["agreement_span"]
        rows.append(
            {
                "id": e.id,
                "group": e.group,
                "status": rep["status"],
                "ref_status": rep["ref_status"],
                "same_outcome": rep["status"] == rep["ref_status"],
                "t_end": rep["t_end"],
                "ref_t_end": rep["ref_t_end"],
                "agreement_time": rep["agreement_time"],
                "agrees_throughout": not rep["agreement_diverged"],
                "agreement_fraction": rep["agreement_time"] / span if span > 0 else 1.0,
                "within_bound": rep["within_bound"],
            }
        )
    return rows


def group_summary(rows: list[dict], groups: dict) -> list[tuple]:
    """Rows ``(group title, n, completed, singular, overflow, same outcome under
    DOP853, agree within tolerance throughout, within energy bound / bounded)``."""
    out = []
    for gid, g in groups.items():
        rs = [r for r in rows if r["group"] == gid]
        if not rs:
            continue
        bounded = [r for r in rs if r["within_bound"] is not None]
        out.append(
            (
                g.title,
                len(rs),
                sum(r["status"] == "completed" for r in rs),
                sum(r["status"] == "singular" for r in rs),
                sum(r["status"] == "overflow" for r in rs),
                sum(r["same_outcome"] for r in rs),
                sum(r["agrees_throughout"] for r in rs),
                f"{sum(bool(r['within_bound']) for r in bounded)}/{len(bounded)}",
            )
        )
    return out


def verdict_counts(ledger) -> dict:
    """Count the ``verdict`` values of a claims ledger.

    Accepts a list of claim dicts, or a dict holding such a list under
    ``"claims"``; each claim needs a ``"verdict"`` (``ValueError`` otherwise).
    """
    claims = ledger.get("claims", ledger) if isinstance(ledger, dict) else ledger
    if isinstance(claims, dict):
        claims = list(claims.values())
    counts: dict = {}
    for i, c in enumerate(claims):
        if not isinstance(c, dict) or "verdict" not in c:
            raise ValueError(f"ledger claim {i} has no 'verdict': {c!r}")
        counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
    return dict(sorted(counts.items()))


def png_image(fig):
    """``fig`` as a PNG image output (``IPython.display.Image``), drawn once with its own margins.

    The inline backend draws a figure twice to crop it to its tight bounding
    box; a figure that sets its margins itself (like the thumbnail grids of
    :mod:`sam.book.pages.periodicfigures`) needs one draw only.
    """
    import io

    from IPython.display import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return Image(data=buf.getvalue(), format="png")


#: What :func:`typeset_numbers` leaves alone within a line: inline code, link targets, maths already typeset (code
#: blocks are found by :func:`_code_blocks`, which pairs the fences).
_PROTECTED = re.compile(r"(`+)[^`\n]+?\1|\]\([^)]*\)|\$\$.*?\$\$|\$[^$\n]+\$", re.S)
_FENCE = re.compile(r"^[ \t]{0,3}(`{3,}|~{3,})[ \t]*(.*?)[ \t]*$")


def _code_blocks(text: str) -> list:
    """``[(start, end)]`` of the fenced code blocks of ``text`` (Markdown), their fences paired as MyST pairs them:
    a fence with a ``{directive}`` opens prose (a dropdown's content), a bare fence at least as long as the
    innermost open directive's closes it, any other fence opens code that the next bare fence of its kind, at
    least as long, closes (a directive's closing fence is never read as code's opening, nor a four-backtick
    directive as a three-backtick code fence)."""
    blocks, directives, code, pos = [], [], None, 0
    for line in text.splitlines(keepends=True):
        m = _FENCE.match(line)
        if code is not None:
            start, fence = code
            if m and m.group(1)[0] == fence[0] and len(m.group(1)) >= len(fence) and not m.group(2):
                blocks.append((start, pos + len(line)))
                code = None
        elif m:
            fence, info = m.group(1), m.group(2)
            if info.startswith("{"):
                directives.append(fence)
            elif not info and directives and fence[0] == directives[-1][0] and len(fence) >= len(directives[-1]):
                directives.pop()
            elif "`" not in info or fence[0] == "~":  # (a backtick in a backtick fence's info: not a fence)
                code = (pos, fence)
        pos += len(line)
    if code is not None:  # an unclosed code block runs to the end
        blocks.append((code[0], len(text)))
    return blocks


def typeset_numbers(text: str) -> str:
    """``text`` (Markdown) with every number's sign a minus sign (:func:`minus_signs`) and every number in e-notation
    written by the book's one rule
    (:mod:`sam.book.pages.numberformat`) in MathJax (``1e-09`` is ``$10^{-9}$``, ``6.555e-06`` is
    ``$6.555 \\times 10^{-6}$``, ``1.8e+00`` is ``1.8``, ``0.0e+00`` is ``0``), inside maths too; code spans
    and link targets are left as they are.

    >>> print(typeset_numbers("residual 7.83e-09, `1e-3`, $r (1 + 1e-09)$"))
    residual $7.83 \\times 10^{-9}$, `1e-3`, $r (1 + 10^{-9})$
    """
    out, pos = [], 0
    for start, end in _code_blocks(text):
        out += [_typeset_inline(text[pos:start]), text[start:end]]
        pos = end
    out.append(_typeset_inline(text[pos:]))
    return "".join(out)


#: A hyphen-minus that is a number's sign ("-90", "(-0.5"): not after a letter, digit, point or a hyphen (an id
#: ``pivot-mu2``, a date ``2026-12-24``, e-notation ``1e-09``, a range ``24-25``), nor in a path or an anchor; a
#: number in e-notation keeps it (:mod:`sam.book.pages.numberformat` typesets it with its sign, in MathJax).
_SIGN_HYPHEN = re.compile(r"(?<![\w.\-/#\u2011\u2212+^{_])-(?=\d)(?!\d*(?:\.\d+)?[eE][+-]?\d)")


def minus_signs(text: str) -> str:
    """``text`` (prose, no maths or code) with each number's sign written as the minus sign U+2212, as MathJax and
    :func:`sam.analysis.vocabulary.case_label` write it: ``-90`` is ``−90``, ``pivot-mu2`` and ``1e-09`` keep theirs.

    >>> minus_signs("θ₀ = -90, (-0.5 s), pivot-mu2, 2026-12-24, 1e-09")
    'θ₀ = −90, (−0.5 s), pivot-mu2, 2026-12-24, 1e-09'
    """
    return _SIGN_HYPHEN.sub("\u2212", text)


def _prose_numbers(text: str) -> str:
    """Prose (no maths, no code): e-notation typeset (:mod:`sam.book.pages.numberformat`, which may write a number
    as a decimal, ``-1.66e-03`` as ``-0.00166``), then every sign outside the maths it wrote a minus sign."""
    parts = NF.mathjax_text(text).split("$")
    return "$".join(minus_signs(x) if i % 2 == 0 else x for i, x in enumerate(parts))


def _typeset_inline(text: str) -> str:
    out, pos = [], 0
    for m in _PROTECTED.finditer(text):
        out.append(_prose_numbers(text[pos : m.start()]))
        seg = m.group(0)
        out.append(NF.mathjax_text(seg, in_math=True) if seg.startswith("$") else seg)
        pos = m.end()
    out.append(_prose_numbers(text[pos:]))
    return "".join(out)


def sci_md(x: float, digits: int = 1):
    """``x`` in e-notation with ``digits`` decimals, typeset (:func:`typeset_numbers`), as an
    ``IPython.display.Markdown`` to glue and paste with ``{glue:md}`key:myst```."""
    from IPython.display import Markdown

    return Markdown(typeset_numbers(f"{float(x):.{digits}e}"))


def cut(text: str, n: int, tail: str = " ...") -> str:
    """``text`` shortened at a word to at most about ``n`` characters plus ``tail``, never inside a ``$...$``
    formula (the cut moves back before an unclosed one)."""
    if len(text) <= n:
        return text
    kept = text[: max(1, n - len(tail))].rsplit(" ", 1)[0]
    if kept.count("$") % 2:
        kept = kept[: kept.rfind("$")].rstrip()
    return kept.rstrip(",;:") + tail


def markdown_values(values: dict) -> dict:
    """``{name: IPython.display.Markdown}`` of ``values`` (Markdown text, numbers already formatted), each typeset as
    :func:`say` typesets prose (:func:`typeset_numbers`): what a chapter glues for its notebook's Markdown cells to
    paste inline with ``{glue:md}`prefix/name:myst``` (the prose in the notebook, the values computed here)."""
    from IPython.display import Markdown

    return {name: Markdown(typeset_numbers(str(text))) for name, text in values.items()}


def _nobreak(m: re.Match) -> str:
    return m.group(0).replace("-", "\u2011")


def unbroken_numbers(text: str) -> str:
    """``text`` with every hyphen between digits in a table row (a line that starts with ``|``) non-breaking
    (:data:`_NUMBER_HYPHEN`), so that a narrow cell never splits a date or a range over two lines."""

    def row(line: str) -> str:  # outside the row's formulas ($...$: MathJax's minus stays its own)
        parts = line.split("$")
        return "$".join(_NUMBER_HYPHEN.sub(_nobreak, x) if i % 2 == 0 else x for i, x in enumerate(parts))

    return "\n".join(row(line) if line.lstrip().startswith("|") else line for line in text.split("\n"))


def say(text) -> None:
    """Display ``text`` as Markdown in a notebook (the chapters' one way to print prose and tables), its e-notation
    numbers typeset (:func:`typeset_numbers`) and no number of a table breakable (:func:`unbroken_numbers`)."""
    from IPython.display import Markdown, display

    display(Markdown(unbroken_numbers(typeset_numbers(text)) if isinstance(text, str) else text))


def display_figures(figs) -> None:
    """Display each figure of ``figs`` in the notebook, closing it once shown (the chapters' figure loops)."""
    import matplotlib.pyplot as plt
    from IPython.display import display

    for fig in figs:
        display(fig)
        plt.close(fig)


def show_table(headers, rows) -> None:
    """Display a Markdown table in a notebook (:func:`markdown_table` shown by :func:`say`)."""
    say(markdown_table(headers, rows))
