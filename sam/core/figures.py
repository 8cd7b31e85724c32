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

__all__ = [
    "PAPER_SIGN",
    "PAPER_ZERO_LOCATION",
    "PAPER_COLOR",
    "paper_title",
    "paper_figure",
    "draw_paper_axes",
    "OverflowTrajectoryError",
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
    return (
        r"SAM for $\mu = %.3f$, $r_0 = %.3f$, $\theta_0 = %.3f^\circ$, $t_{max} = %.2f$"
        % (mu, r0, theta0_deg, t_max)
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
    an ``"overflow"`` trajectory, as the paper does.
    """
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
