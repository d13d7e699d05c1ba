"""Youla design (general toolkit): orthonormal bases of stable rational functions for the Youla
parameter (``basis``).  The truck's limit of performance built on them is :mod:`synth.benchmark.limit`."""

from synth.youla.basis import DiscreteBasis, OrthonormalBasis, discrete_basis, laguerre, takenaka_malmquist

__all__ = ["OrthonormalBasis", "takenaka_malmquist", "laguerre", "DiscreteBasis", "discrete_basis"]
