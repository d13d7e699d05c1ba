"""Studies over many designs: Pareto fronts (general toolkit)."""
