"""Figures drawn the way the seed paper's Program 1 draws them.

One generator per figure: the notebooks, the command line and the tests call
these functions, never a copy of them.

The paper integrates ``[r0, rdot0, -theta0, -thetadot0]`` ("thetas are
negative to agree with the diagram") and plots ``(theta, r)`` on polar axes
with the zero at the bottom ("S") and matplotlib's default counter-clockwise
direction, with the *un-negated* ``theta0`` in the title. ``sam.simulate``
integrates the state as given, and the equations are symmetric under
``theta -> -theta`` (bit for bit: ``sin`` is odd and ``cos`` even), so the
paper's curve is ``(-theta, r)`` of our trajectory, titled with our theta0.
A caption "theta0 = +90 deg" therefore starts on the left.
"""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

__all__ = [
    "PAPER_SIGN",
    "PAPER_ZERO_LOCATION",
    "PAPER_COLOR",
    "paper_title",
    "paper_figure",
    "draw_paper_axes",
    "OverflowTrajectoryError",
    "FADED_ALPHA",
    "si_title",
    "zero_velocity_radius",
    "draw_energy_bound",
    "trust_figure",
    "theta_ticks",
]

#: The paper's sign flip of the angle (display only).
PAPER_SIGN = -1.0
#: ``ax.set_theta_zero_location("S")`` in Program 1.
PAPER_ZERO_LOCATION = "S"
#: ``color='r', linewidth=1`` in Program 1.
PAPER_COLOR = "r"
PAPER_LINEWIDTH = 1.0


class OverflowTrajectoryError(ValueError):
    """Raised when asked to draw an ``"overflow"`` trajectory.

    The paper abandons plotting in that case "to avoid an erroneous display".
    """


def paper_title(mu: float, r0: float, theta0_deg: float, t_max: float) -> str:
    """Program 1's title, in mathtext, e.g.
    ``SAM for mu = 2.394, r0 = 1.000, theta0 = 90.000 deg, t_max = 80.00``."""
    return r"SAM for $\mu = %.3f$, $r_0 = %.3f$, $\theta_0 = %.3f^\circ$, $t_{max} = %.2f$" % (
        mu,
        r0,
        theta0_deg,
        t_max,
    )


def draw_paper_axes(ax, traj, *, sign: float = PAPER_SIGN, zero_location: str = PAPER_ZERO_LOCATION):
    """Draw ``traj`` on an existing polar ``ax`` in the paper's style."""
    if traj.status == "overflow":
        raise OverflowTrajectoryError(traj.message)
    ax.set_theta_zero_location(zero_location)
    ax.plot(sign * traj.theta, traj.r, color=PAPER_COLOR, linewidth=PAPER_LINEWIDTH)
    ax.grid(True)
    return ax


def paper_figure(traj, *, figsize=(6.4, 4.8), dpi=100, title: bool = True) -> Figure:
    """The paper's polar figure of a trajectory; returns the ``Figure``.

    Never calls ``plt.show()``. Refuses (``OverflowTrajectoryError``) to draw
    an ``"overflow"`` trajectory, as the paper does; ``TypeError`` for anything but a trajectory.
    """
    from sam.core.trajectory import PolarTrajectory

    if not isinstance(traj, PolarTrajectory):
        raise TypeError(f"traj must be a sam.Trajectory (from sam.simulate), not a {type(traj).__name__}")
    if traj.status == "overflow":
        raise OverflowTrajectoryError(traj.message)
    fig = plt.figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot(111, projection="polar")
    draw_paper_axes(ax, traj)
    if title:
        ax.set_title(
            paper_title(traj.mu, traj.initial.r0, math.degrees(traj.initial.theta0), traj.config.t_max),
            y=1.06,
        )
    return fig


#: Opacity of the part of a curve drawn after it stops following the accurate orbit.
FADED_ALPHA = 0.25
#: Colour of the energy bound (the zero-velocity curve).
BOUND_COLOR = "0.45"


def si_title(mu: float, r0: float, theta0_deg: float, t_max: float, gamma: float = 0.0) -> str:
    """The book's title of a run, with SI units: ``mu = 2.394, r0 = 1 m, theta0 = +90 deg, t_max = 80 s`` in
    mathtext: the degree sign set against its number (``^\\circ`` stood apart from it) and the word subscript
    upright; a damped run (``gamma > 0``, 1/s) gives its damping rate.

    >>> print(si_title(2.394, 1.0, -90.0, 80.0))
    $\\mu = 2.394$, $r_0 = 1$ m, $\\theta_0 = -90$°, $t_{\\mathrm{max}} = 80$ s
    """
    title = r"$\mu = %g$, $r_0 = %g$ m, $\theta_0 = %+g$°, $t_{\mathrm{max}} = %g$ s" % (mu, r0, theta0_deg, t_max)
    # a damped run says so: without it, its title was the undamped run's (review 12)
    return title + (r", $\gamma = %g$ s$^{-1}$" % gamma if gamma else "")


def zero_velocity_radius(theta, mu: float, r0: float, theta0: float):
    """The energy bound of a start from rest: ``r0 (mu - cos theta0) / (mu - cos theta)`` (m), ``inf`` where the
    denominator is not positive (no bound in that direction)."""
    import numpy as np

    den = mu - np.cos(theta)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, r0 * (mu - math.cos(theta0)) / den, np.inf)


def draw_energy_bound(ax, traj, r_top: float, **plot_kwargs) -> bool:
    """Draw on the paper's polar ``ax`` the energy bound of ``traj``'s start from rest (the zero-velocity curve,
    :func:`zero_velocity_radius`), dashed grey, where it comes within ``1.5 * r_top`` of the pivot; nothing when the
    run does not start from rest, when ``mu - cos(theta0) <= 0`` (no positive bound) or when no part of the curve is
    within ``r_top``. ``plot_kwargs`` go to ``ax.plot`` (a label; ``scalex=False, scaley=False`` to keep the limits).
    Returns whether it drew. The figure pages (:func:`trust_figure`) and the explorer draw it this one way."""
    import numpy as np

    ini = traj.initial
    if ini.rdot0 != 0 or ini.thetadot0 != 0 or traj.mu - math.cos(ini.theta0) <= 0:
        return False
    grid = np.linspace(-math.pi, math.pi, 721)
    rb = zero_velocity_radius(grid, traj.mu, ini.r0, ini.theta0)
    if not np.any(np.isfinite(rb) & (rb <= r_top)):
        return False
    ax.plot(
        PAPER_SIGN * grid,
        np.where(rb <= 1.5 * r_top, rb, np.nan),
        color=BOUND_COLOR,
        lw=0.8,
        ls="--",
        **plot_kwargs,
    )
    return True


def theta_ticks(sign: float = PAPER_SIGN, step_deg: int = 45) -> tuple[list, list]:
    """``(display angles in degrees, labels)`` for a polar axis whose angle is drawn as ``sign * theta``: each tick
    labelled with the physical angle $\\theta$ it shows, in (-180°, 180°] with its sign (a true minus), so that a
    reader reads $\\theta$ off the figure and not the display angle (with the paper's flip, the left side is
    $\\theta$ = +90°, where matplotlib's own labels say 270°).

    >>> theta_ticks()[1][:3]
    ['0°', '−45°', '−90°']
    """
    shown, labels = [], []
    for d in range(0, 360, step_deg):
        th = (sign * d + 180.0) % 360.0 - 180.0
        th = 180.0 if th == -180.0 else th
        shown.append(float(d))
        sign_text = "" if th in (0.0, 180.0) else ("+" if th > 0 else "\u2212")  # a true minus
        labels.append(f"{sign_text}{abs(th):g}°")
    return shown, labels


def trust_figure(traj, *, solid_until: float | None = None, figsize=(6.4, 5.4), dpi=100) -> Figure:
    """The paper's polar figure of ``traj`` with what the reader may trust drawn on it.

    The curve is solid up to ``solid_until`` (s; the time up to which the paper's RK4 follows the accurate orbit,
    ``None``: the whole run) and faded after it; the energy bound of a start from rest (the zero-velocity curve,
    :func:`zero_velocity_radius`) is drawn dashed where it falls inside the plot; the radius axis is labelled with
    its unit, the angle ticks give the physical angle (:func:`theta_ticks`), a singular run's last point is marked
    with its time, and the title gives the run in SI units.
    The paper's conventions (sign flip, zero at the bottom,
    red line of width 1) are kept. Refuses an ``"overflow"`` run, as the paper does.
    """
    import numpy as np

    if traj.status == "overflow":
        raise OverflowTrajectoryError(traj.message)
    fig = plt.figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot(111, projection="polar")
    ax.set_theta_zero_location(PAPER_ZERO_LOCATION)
    n = len(traj.t) if solid_until is None else int(np.searchsorted(traj.t, solid_until, side="right"))
    th, r = PAPER_SIGN * traj.theta, traj.r
    gamma = float(getattr(traj.params, "gamma", 0.0) or 0.0)  # a damped model's rate (1/s); the paper has none
    program = "the paper's RK4 with damping" if gamma else "the paper's program"
    ax.plot(th[:n], r[:n], color=PAPER_COLOR, linewidth=PAPER_LINEWIDTH, label=f"{program}, following the orbit")
    if n < len(traj.t):
        ax.plot(
            th[max(n - 1, 0) :],
            r[max(n - 1, 0) :],
            color=PAPER_COLOR,
            linewidth=PAPER_LINEWIDTH,
            alpha=FADED_ALPHA,
            label=f"after {solid_until:.2f} s: {program} only",
        )
    if traj.status == "singular":  # where the paper's program stops: the mass came within its threshold
        ax.plot(
            th[-1:],
            r[-1:],
            "o",
            color="black",
            markersize=5,
            label=f"the run stops at {traj.t_end:.3f} s (singular: within the threshold of the pulley)",
        )
    r_top = 1.08 * float(np.max(r))
    draw_energy_bound(ax, traj, r_top, label="energy bound (start from rest)")
    ax.set_rmax(r_top)
    ax.set_thetagrids(*theta_ticks())  # the physical angle, not the display angle
    ax.set_rlabel_position(112.5)
    # Review 12: seven radius labels crowded the pivot, where a chaotic orbit overdraws them: at most four,
    # none at the pivot, each on a white ground so that it reads over the curve
    ticks = [t for t in MaxNLocator(nbins=4).tick_values(0.0, r_top) if 0.0 < t <= r_top]
    ax.set_rticks(ticks)
    for label in ax.get_yticklabels():
        label.set_bbox({"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.0})
    ax.yaxis.set_zorder(2.5)  # the radius labels over the curve (zorder 2), not under it
    ax.text(math.radians(101), r_top * 1.2, "r (m)", ha="center", va="center", fontsize=9)
    ax.grid(True)
    ini = traj.initial
    ax.set_title(si_title(traj.mu, ini.r0, math.degrees(ini.theta0), traj.config.t_max, gamma), y=1.08, fontsize=11)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=1, fontsize=8, frameon=False)
    fig.subplots_adjust(bottom=0.2)
    return fig
