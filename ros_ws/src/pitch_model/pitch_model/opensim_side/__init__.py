"""Code that imports ``opensim``: run only as its own process (its CasADi clashes with ours)."""
