"""Repository-wide pytest setup: the test run switches the notebooks to their short runs."""

import os

import matplotlib

# Notebooks (run by nbmake in their own kernels) inherit this and shorten horizons and sweeps;
# they never skip a check.  See nonholonomic.config.test_mode.
os.environ.setdefault("NONHOLONOMIC_TEST_MODE", "1")
matplotlib.use("Agg")
