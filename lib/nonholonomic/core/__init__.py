"""The core: the symbolic model, its compiled numerics, the singularity guard, argument checks."""
