"""Realization of a designed controller: reduction, quantization, export (general toolkit)."""
