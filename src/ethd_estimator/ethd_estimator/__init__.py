"""Finger estimator: polygon centre / circle fit, Kalman extrapolation, node."""
