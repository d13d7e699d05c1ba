"""Studies over many designs (general toolkit): Pareto fronts (``pareto``), running many independent
tasks on a process pool or a Dask cluster (``runner``), regression of metrics against committed
baselines with per-metric tolerances (``regress``)."""
