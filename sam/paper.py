"""The seed paper's Program 1, re-implemented in plain Python as the reference.

This module is deliberately *not* fast and *not* shared with the rest of the
package: it is the paper's algorithm written in the paper's style (numpy
arrays of four components, numpy scalar functions, a ``try``/``except
FloatingPointError`` around each step), kept so that

* the compiled :func:`sam.simulate` can be tested for bit-identity with it, and
* ``benchmarks/`` can time it as the speed baseline.

The only changes from the printed listing: no globals (the parameters are
arguments), no printing and no plotting, the initial state is taken as given
(the listing negates the angles, which :mod:`sam.figures` does for display),
and underflow is not trapped (the listing's ``seterr(all='raise')`` would
abort on a harmless subnormal; see :mod:`sam.integrate`).
"""
from __future__ import annotations

from numpy import array, cos, errstate, sin, zeros

__all__ = ["program1"]


def program1(mu, r0, rdot0, theta0, thetadot0, g=9.8, step=0.001, maxtime=20, threshold=0.01):
    """Run the paper's RK4 loop.

    Returns ``(variables, i_last, status)``: ``variables`` is the
    ``(indices, 4)`` array of the listing (rows after ``i_last`` are zero, as
    in the paper), ``i_last`` the index of the last computed row and
    ``status`` one of ``"completed"``, ``"singular"``, ``"overflow"``.
    """

    def RKaccel(variables, times):
        radius = variables[0]
        radiusdot = variables[1]
        theta = variables[2]
        thetadot = variables[3]

        radiusdotdot = ((radius / (1 + mu)) * ((thetadot) ** 2)) + (((g * cos(theta)) - (g * mu)) / (1 + mu))
        thetadotdot = -((g * sin(theta)) / radius) - (2 * ((radiusdot) * (thetadot)) / radius)

        return array([radiusdot, radiusdotdot, thetadot, thetadotdot])

    indices = int(maxtime / step)
    times = [i * step for i in range(indices)]
    variables = zeros([indices, 4], dtype=float)
    variables[0] = array([r0, rdot0, theta0, thetadot0])

    status = "completed"
    i_last = indices - 1
    with errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
        for i in range(indices - 1):
            try:
                if variables[i][0] <= (threshold * r0):
                    status = "singular"
                    i_last = i
                    break

                k1 = step * RKaccel(variables[i], times[i])
                k2 = step * RKaccel(variables[i] + k1 / 2, times[i] + step / 2)
                k3 = step * RKaccel(variables[i] + k2 / 2, times[i] + step / 2)
                k4 = step * RKaccel(variables[i] + k3, times[i] + step)

                variables[i + 1] = variables[i] + k1 / 6 + k2 / 3 + k3 / 3 + k4 / 6

            except FloatingPointError:
                status = "overflow"
                i_last = i
                break
    return variables, i_last, status
