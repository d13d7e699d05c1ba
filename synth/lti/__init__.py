"""LTI tools of the general toolkit: generalized plants, norms, discretization and the sampled-data kernel.

No truck names and no benchmark numbers live here (see docs/architecture.md).
"""
