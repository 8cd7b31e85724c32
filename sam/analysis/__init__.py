"""The analysis layer: what the runs mean.

Diagnostics, the classification of motions, periodic orbits, collisions,
decidability scans, sweeps (and their cluster executor), the symbolic
derivations and the paper's own code as data. Imports only :mod:`sam.core`.
"""
