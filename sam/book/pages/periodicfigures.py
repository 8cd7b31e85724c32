"""Figures of the brake-orbit scan (:func:`sam.analysis.periodic.scan_brake_orbits`).

Each orbit is drawn over one minimal period the way the paper draws its
figures (:func:`sam.core.figures.draw_paper_axes`: polar axes, zero at the bottom,
the paper's sign flip of the angle), re-integrated with the paper's RK4 at the
scan's step. The panels are small, so the line is thinner than the paper's
(:data:`THUMB_LINEWIDTH`) and there are no tick labels.
"""

from __future__ import annotations

import math
import numbers
import statistics

import matplotlib.pyplot as plt
from matplotlib.figure import Figure
from matplotlib.text import Text

from sam.analysis.periodic import SHAPES, orbit_shape
from sam.core.figures import draw_paper_axes
from sam.core.integrate import simulate
from sam.core.runspec import THRESHOLD

__all__ = [
    "brake_orbit_trajectory",
    "brake_orbits_figure",
    "check_layout",
    "scan_figures",
    "THUMB_LINEWIDTH",
    "periods_figure",
    "panel_label",
    "PRINTED_LABEL_SIZE",
    "spread_labels",
    "selected_matches",
    "selection_figure",
]

#: Line width of the small panels (the paper's figures use 1.0 at full size).
THUMB_LINEWIDTH = 0.6


def brake_orbit_trajectory(b, threshold: float = THRESHOLD):
    """One minimal period of a scanned orbit (:class:`sam.analysis.periodic.BrakeOrbit`), RK4 at its step."""
    p = b.orbit
    return simulate(p.mu, theta0=p.theta0, r0=p.r0, g=p.g, t_max=p.period + p.dt, dt=p.dt, threshold=threshold)


def brake_orbits_figure(
    orbits,
    *,
    ncols: int = 8,
    size: float = 1.45,
    labels=None,
    threshold: float = THRESHOLD,
    dpi: int = 72,
    title_size: float = 6.5,
) -> Figure:
    """A grid of small polar plots, one per orbit, titled with ``mu*`` and the minimal period.

    Parameters
    ----------
    orbits : sequence of BrakeOrbit
        At least one.
    ncols : int
        Panels per row (>= 1).
    size : float
        Width and height of one panel, inches (> 0).
    labels : sequence of str, optional
        An extra title line per orbit (e.g. the printed figure it matches).
    threshold : float
        Singularity threshold of the re-integration, fraction of ``r0``.
    dpi : int
        Resolution of the figure (the panels are small; 72 keeps a page of 200 orbits light).
    title_size : float
        Font size of the panels' titles, pt.
    """
    orbits = list(orbits)
    if not orbits:
        raise ValueError("orbits must not be empty")
    if int(ncols) < 1:
        raise ValueError(f"ncols must be >= 1 (got {ncols!r})")
    if not (math.isfinite(size) and size > 0):
        raise ValueError(f"size must be > 0 (got {size!r})")
    if labels is not None and len(labels) != len(orbits):
        raise ValueError(f"labels must have one entry per orbit ({len(orbits)}, got {len(labels)})")
    ncols = min(int(ncols), len(orbits))
    nrows = -(-len(orbits) // ncols)
    # inches of title above each panel (three or two lines), in proportion to the titles' size
    th = (0.38 if labels is not None else 0.27) * title_size / 6.5
    height = nrows * (size + th)
    fig = plt.figure(figsize=(ncols * size, height), dpi=dpi)
    for i, b in enumerate(orbits):
        ax = fig.add_subplot(nrows, ncols, i + 1, projection="polar")
        draw_paper_axes(ax, brake_orbit_trajectory(b, threshold))
        ax.lines[-1].set_linewidth(THUMB_LINEWIDTH)
        # no tick labels (the grid stays): matplotlib then lays out no tick text, the cost of 200 panels
        ax.tick_params(labelbottom=False, labelleft=False, pad=0)
        title = f"$\\mu^*$ = {b.mu:.4f}\nT = {b.period:.3f} s"
        if labels is not None and labels[i]:
            title += "\n" + labels[i]
        ax.set_title(title, fontsize=title_size, pad=2, y=1.0)  # a fixed y: no search for overlapping tick labels
    # fixed margins (tight_layout would draw the figure twice): panels fill the width, titles above each
    fig.subplots_adjust(left=0.01, right=0.99, bottom=0.02 / nrows, top=1 - th / height, wspace=0.08, hspace=th / size)
    return fig


def panel_label(number: int, match) -> str:
    """A panel's last title line: its number in the chapter's table and, for an orbit within rounding of a printed
    figure (``match.shown``), that figure's printed ``mu`` (reader words, not the catalogue id)."""
    return f"#{number}" + (f", printed \u03bc = {match.figure_mu:g}" if match.shown else "")


def check_layout(per_figure, ncols) -> None:
    """Raise ``ValueError`` naming ``per_figure`` or ``ncols`` unless each is an integer >= 1
    (the chapter checks them before its scan)."""
    for name, value in (("per_figure", per_figure), ("ncols", ncols)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
            raise ValueError(f"{name} must be an integer >= 1 (got {value!r}); allowed range: [1, inf)")


def scan_figures(matches, *, per_figure: int, ncols: int, threshold: float = THRESHOLD):
    """The figures of the chapter (``notebooks/periodic_orbits.ipynb``): :func:`brake_orbits_figure` of
    ``per_figure`` orbits at a time, yielded one by one (the caller closes each).

    ``matches`` are :class:`sam.book.chapters.periodic_orbits.PrintedMatch`, one per orbit in the scan's order;
    each panel is labelled with its number (from 1, as in the chapter's table) and, for an orbit within rounding
    of a printed figure, that figure's printed ``mu`` (:func:`panel_label`).
    """
    check_layout(per_figure, ncols)
    for start in range(0, len(matches), per_figure):
        chunk = matches[start : start + per_figure]
        labels = [panel_label(start + i + 1, m) for i, m in enumerate(chunk)]
        yield brake_orbits_figure([m.orbit for m in chunk], ncols=ncols, labels=labels, threshold=threshold)


def spread_labels(centres, widths, lo: float, hi: float, gap: float = 0.0) -> list:
    """Centres of labels on a line, as near to ``centres`` as they can be with none overlapping: label ``i`` is
    ``widths[i]`` wide, neighbours at least ``gap`` apart, all within ``[lo, hi]`` when they fit there.

    ``centres`` must be sorted. Labels that would overlap are merged into one run, centred on the mean of its
    wanted centres (least squares) and moved inside ``[lo, hi]``; runs that then overlap are merged again.
    Returns the new centres in the same order (a pure function of its arguments: same inputs, same layout).
    """
    centres, widths = [float(c) for c in centres], [float(w) + gap for w in widths]
    if any(b < a for a, b in zip(centres, centres[1:], strict=False)):
        raise ValueError("centres must be sorted")
    runs = []  # [first index, last index, left edge]
    for i in range(len(centres)):
        runs.append([i, i, 0.0])
        while True:
            first, last, _ = runs[-1]
            w = widths[first : last + 1]
            offsets = [sum(w[:k]) + w[k] / 2 for k in range(len(w))]  # each label's centre from the run's left edge
            left = statistics.fmean(c - o for c, o in zip(centres[first : last + 1], offsets, strict=True))
            left = max(lo - gap / 2, min(left, hi + gap / 2 - sum(w)))
            runs[-1][2] = left
            if len(runs) > 1:
                pfirst, plast, pleft = runs[-2]
                if pleft + sum(widths[pfirst : plast + 1]) > left:
                    runs[-2:] = [[pfirst, last, 0.0]]
                    continue
            break
    out = []
    for first, last, left in runs:
        x = left
        for k in range(first, last + 1):
            out.append(x + widths[k] / 2)
            x += widths[k]
    return out


#: Font size of the printed-mu labels above the scatter, pt.
PRINTED_LABEL_SIZE = 8.5


def periods_figure(matches, printed, *, width: float = 5.2, height: float = 3.4, dpi=130) -> Figure:
    """Every orbit of the scan as a point (``mu*``, minimal period), marked by its shape
    (:func:`sam.analysis.periodic.orbit_shape`: a pendulum-like smile, two turning points round the pivot, or
    loops), with the printed figures' ``mu`` as vertical lines.

    ``matches``: :class:`sam.book.chapters.periodic_orbits.PrintedMatch` per orbit; ``printed``: ``(FigureEntry, orbit,
    distance)`` per printed figure.

    Each printed ``mu`` is labelled once, above the axes, upright text turned a quarter turn, joined by a leader to
    its line; labels of close values are spread apart (:func:`spread_labels`) so that no two overlap. The legend is
    below the axes, where it covers no point. The margins are measured from the texts drawn, in inches, so the
    figure is laid out once (``width`` by the axes' ``height`` plus those margins, inches).
    """
    left, right = 0.7, 0.25  # inches: the y tick labels and axis label; room for the last x tick label
    fig = plt.figure(figsize=(width, height), dpi=dpi)
    ax = fig.add_axes((0, 0, 1, 1))
    shape = [orbit_shape(m.orbit.orbit.turning_points, m.orbit.encircles) for m in matches]
    for kind, marker, label in (
        (SHAPES[0], "o", "smile (two turning points, less than a turn)"),
        (SHAPES[1], "s", "two turning points, round the pivot between them"),
        (SHAPES[2], "^", "loops (more turning points)"),
    ):
        group = [m for m, k in zip(matches, shape, strict=True) if k == kind]
        ax.scatter(
            [m.orbit.mu for m in group], [m.orbit.period for m in group], s=14, marker=marker, label=label, zorder=2
        )
    shown = [m for m in matches if m.shown]
    if shown:
        ax.scatter(
            [m.orbit.mu for m in shown],
            [m.orbit.period for m in shown],
            s=80,
            facecolors="none",
            edgecolors="k",
            linewidths=1.0,
            label="within rounding of a printed figure",
            zorder=3,
        )
    mus = sorted({float(e.mu) for e, _, _ in printed})
    for mu in mus:
        ax.axvline(mu, color="0.6", lw=0.6, ls=":", zorder=1)
    ax.plot([], [], color="0.6", lw=0.6, ls=":", label="a printed figure's $\\mu$ (paper, Wikipedia)")
    ax.set_xlabel("$\\mu^*$ (the exactly periodic mass ratio)")
    ax.set_ylabel("minimal period $T$ (s)")
    ax.set_ylim(0, max((m.orbit.period for m in matches), default=1.0) * 1.05)
    ax.set_xlim(ax.get_xlim())  # frozen: the labels are placed in the axes' own units
    # two columns where they fit the figure's width, else one (a phone-sized figure: 9 pt legible at 388 px)
    renderer = fig.canvas.get_renderer()
    for ncol in (2, 1):
        legend = fig.legend(*ax.get_legend_handles_labels(), loc="lower center", ncol=ncol, fontsize=9, frameon=False)
        if ncol == 1 or legend.get_window_extent(renderer).width <= (width - 0.1) * fig.dpi:
            break
        legend.remove()

    # the labels, first where they belong, then measured and spread (the axes' width is fixed by the margins)
    rise = 12.0  # pt from the top of the axes to the foot of a label: the leader's height
    labels = [
        ax.annotate(
            f"{mu:g}",
            (mu, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(0.0, rise),
            textcoords="offset points",
            rotation=90,
            ha="center",
            va="bottom",
            fontsize=PRINTED_LABEL_SIZE,
            color="0.3",
            annotation_clip=False,
            arrowprops=dict(arrowstyle="-", color="0.6", lw=0.5, shrinkA=1.0, shrinkB=0.0),
        )
        for mu in mus
    ]
    per_pt = 72.0 / fig.dpi
    widths = [Text.get_window_extent(t, renderer).width * per_pt for t in labels]
    label_h = max((Text.get_window_extent(t, renderer).height * per_pt for t in labels), default=0.0)
    x0, x1 = ax.get_xlim()
    axes_pt = (width - left - right) * 72.0
    to_pt = axes_pt / (x1 - x0)
    centres = [(mu - x0) * to_pt for mu in mus]
    placed = spread_labels(centres, widths, -left * 72.0 + 2.0, axes_pt + right * 72.0 - 2.0, gap=2.0)
    for t, c, p in zip(labels, centres, placed, strict=True):
        t.xyann = (p - c, rise)

    # the margins, inches: below, the x axis' ticks and label and the legend; above, the leaders and labels
    xaxis_h = ax.xaxis.get_tightbbox(renderer).height / fig.dpi + 0.08
    legend_h = legend.get_window_extent(renderer).height / fig.dpi + 0.05
    bottom = xaxis_h + legend_h
    top = (rise + label_h) / 72.0 + 0.08
    total = height + bottom + top
    fig.set_size_inches(width, total)
    ax.set_position((left / width, bottom / total, 1 - (left + right) / width, height / total))
    legend.set_bbox_to_anchor((0.5, 0.02 / total), transform=fig.transFigure)
    return fig


def selected_matches(matches, n: int = 12) -> list:
    """A small set to draw: every orbit within rounding of a printed figure, then the shortest-period smile and
    loops orbits, then evenly spaced others, at most ``n``, in ``mu*`` order."""
    chosen = [m for m in matches if m.shown]
    rest = [m for m in matches if not m.shown]
    for want in (lambda m: m.orbit.orbit.turning_points == 2, lambda m: m.orbit.orbit.turning_points > 2):
        cand = sorted((m for m in rest if want(m)), key=lambda m: m.orbit.period)
        chosen += [m for m in cand[:2] if m not in chosen]
    others = [m for m in rest if m not in chosen]
    k = max(0, n - len(chosen))
    if k and others:
        step = max(1, len(others) // k)
        chosen += others[::step][:k]
    return sorted(chosen[:n], key=lambda m: m.orbit.mu)


#: Font size of the drawn orbits' titles, pt: three panels a row of 2.2 in, so at a phone's 388-px column a title is
#: 10 x 388 / (3 x 2.2 x 72) = 8.2 px tall (8 pt was 6.5 px), at 1280 px about 15 px.
SELECTION_TITLE_SIZE = 10.0


def selection_figure(matches, *, n: int = 12, ncols: int = 4, threshold: float = THRESHOLD) -> Figure:
    """:func:`brake_orbits_figure` of :func:`selected_matches`, each panel numbered as in the chapter's table and
    labelled with the printed figure it is within rounding of."""
    check_layout(n, ncols)
    number = {id(m): i for i, m in enumerate(matches, 1)}
    few = selected_matches(matches, n)
    labels = [panel_label(number[id(m)], m) for m in few]
    return brake_orbits_figure(
        [m.orbit for m in few],
        ncols=min(ncols, len(few)),
        size=2.2,
        labels=labels,
        threshold=threshold,
        dpi=100,
        title_size=SELECTION_TITLE_SIZE,
    )
