"""Vehicle-level evaluations on top of the analyses: responses by name, transmissibility, unbalance."""
