"""The atlas figures of the book (the sweep against ``mu``, thumbnails in the paper's style).

Part of :mod:`sam.sweeps` (which re-exports its public names).
"""
from __future__ import annotations

import numpy as np

from ..trajectory import STATUSES
from .grid import SweepRow, as_columns

__all__ = ["atlas_figure", "catalogue_marks", "thumbnail_figure"]

# --------------------------------------------------------------------------
# the atlas (book)
# --------------------------------------------------------------------------
def catalogue_marks(entries, *, mu_min, mu_max, **run) -> list:
    """Catalogue figures that belong to a sweep: ``[(entry, SweepRow), ...]``.

    An entry belongs when its run parameters (``FigureEntry.simulate_kwargs()``,
    radians) equal ``run`` (the sweep's keyword arguments of :func:`sam.simulate`)
    and ``mu_min <= entry.mu <= mu_max``. Each is integrated
    (``entry.simulate()``) and summarised, so it can be marked on the atlas even
    when its ``mu`` is not on the sweep's grid.
    """
    out = []
    for e in entries:
        kw = e.simulate_kwargs()
        if mu_min <= e.mu <= mu_max and all(kw.get(k) == v for k, v in run.items()):
            out.append((e, SweepRow.from_trajectory(e.simulate())))
    return out


_STATUS_COLORS = {"completed": "tab:blue", "singular": "tab:red", "overflow": "k"}


def atlas_figure(rows, marks=(), *, r0=None, figsize=(9.0, 9.5)):
    """Four panels against mu: outcome, ``t_end``, ``r_min`` and ``r_max`` (with the energy bound).

    Parameters
    ----------
    rows : sequence of SweepRow
    marks : sequence of (FigureEntry, SweepRow)
        Catalogue figures (:func:`catalogue_marks`), drawn as labelled
        vertical lines and open markers.
    r0 : float, optional
        Initial length, drawn as a reference line on the ``r_max`` panel.
    """
    import matplotlib.pyplot as plt

    c = as_columns(rows)
    fig, axes = plt.subplots(4, 1, figsize=figsize, sharex=True, layout="constrained")
    ax_s, ax_t, ax_rmin, ax_rmax = axes
    mu = c["mu"]
    for k, status in enumerate(STATUSES):
        sel = c["status"] == status
        color = _STATUS_COLORS[status]
        ax_s.plot(mu[sel], np.full(sel.sum(), k), "|", ms=12, color=color, label=f"{status} ({sel.sum()})")
        for ax, col in ((ax_t, "t_end"), (ax_rmin, "r_min"), (ax_rmax, "r_max")):
            ax.plot(mu[sel], c[col][sel], ".", ms=2.5, color=color, label=status if ax is ax_rmax else None)
    ax_s.set_yticks(range(len(STATUSES)), STATUSES)
    ax_s.set_ylim(-0.6, len(STATUSES) - 0.4)
    ax_s.set_ylabel("outcome")
    ax_s.legend(loc="upper right", fontsize="small", ncols=3)
    ax_t.set_ylabel(r"$t_{end}$ (s)")
    ax_rmin.set_ylabel(r"$r_{min}$ (m)")
    ax_rmin.set_yscale("log")
    bound = c["energy_bound"]
    finite = np.isfinite(bound)
    ax_rmax.plot(mu[finite], bound[finite], "-", color="tab:green", lw=1.2, label="energy bound")
    if r0 is not None:
        ax_rmax.axhline(r0, color="0.5", lw=0.8, ls=":", label=r"$r_0$")
    ax_rmax.set_ylabel(r"$r_{max}$ (m)")
    ax_rmax.set_yscale("log")
    ax_rmax.set_xlabel(r"$\mu = M/m$")
    for j, (entry, row) in enumerate(marks):
        for ax in axes:
            ax.axvline(row.mu, color="tab:purple", lw=0.8, ls="--", alpha=0.7)
        for ax, col in ((ax_t, "t_end"), (ax_rmin, "r_min"), (ax_rmax, "r_max")):
            ax.plot(row.mu, getattr(row, col), "o", mfc="none", mec="tab:purple", ms=7)
        ax_s.annotate(
            entry.id, (row.mu, STATUSES.index(row.status)), xytext=(2, 6 + 13 * (j % 3)),
            textcoords="offset points", rotation=60, fontsize="x-small", color="tab:purple",
        )
    ax_rmax.legend(loc="upper right", fontsize="small", ncols=2)
    return fig


def thumbnail_figure(trajectories, *, ncols=4, size=2.2):
    """A montage of small paper-style polar plots, titled by mu and outcome."""
    import matplotlib.pyplot as plt

    from ..figures import draw_paper_axes

    trajectories = list(trajectories)
    nrows = max(1, -(-len(trajectories) // ncols))
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(ncols * size, nrows * (size + 0.3)), subplot_kw={"projection": "polar"},
        layout="constrained", squeeze=False,
    )
    for ax in axes.flat[len(trajectories):]:
        ax.set_visible(False)
    for ax, traj in zip(axes.flat, trajectories):
        if traj.status == "overflow":
            ax.set_visible(False)
            continue
        draw_paper_axes(ax, traj)
        ax.set_xticklabels([])
        ax.set_yticklabels([])
        ax.set_title(f"\u03bc = {traj.mu:.3f}\n{traj.status}", fontsize="small")
    return fig
