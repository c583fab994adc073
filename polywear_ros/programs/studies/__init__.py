"""Studies: effects of OOR, curving, parameter sweeps on Dask, the demo-bag generator."""
