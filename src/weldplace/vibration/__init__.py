"""Vibration analysis of accelerometer recordings (the paper's Section 2)."""
