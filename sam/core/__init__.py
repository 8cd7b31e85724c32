"""The core layer: what a run is and how it is integrated.

Parameters and their one schema (:mod:`~sam.core.runspec`, :mod:`~sam.core.params`),
the equations (:mod:`~sam.core.model`), the paper's RK4 (:mod:`~sam.core.rk4`,
:mod:`~sam.core.integrate`), the model interface (:mod:`~sam.core.models`) and the
other models (:mod:`~sam.core.pulleys`, :mod:`~sam.core.twoswing`), trajectories,
the paper's figure, whole-or-nothing files. Imports nothing else of ``sam``.
"""
