//! Bayesian-regularised Levenberg–Marquardt training (being written).
