"""Analysis of a model: controllability (LARC, Kalman, Gramian), linearization, decay fits."""
