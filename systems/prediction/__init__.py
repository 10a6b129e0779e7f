"""Prediction: template libraries, the causal predictor and its calibration, and the
oracle limit (the earliest column at which a chain prefix is unique)."""
