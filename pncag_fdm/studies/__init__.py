"""What drives many flights: the compiled point-mass path, campaigns and their executors (local pool, Dask
cluster), sweeps, model comparisons, random conflicts and the paper's cases.
"""
