"""References and controllers: flat-output references (seed §4.2) and the laws of Chapter 4."""
