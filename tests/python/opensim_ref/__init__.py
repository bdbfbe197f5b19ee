"""Helpers driving the real OpenSim 4.6 arm26 model for the fidelity tests."""
