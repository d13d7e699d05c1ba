"""Controller synthesis of the general toolkit: objectives, LMI and exact (Riccati) solvers, verification."""
