"""The figure-drift gate: the stored artifacts of a build and their comparison with the baselines."""
