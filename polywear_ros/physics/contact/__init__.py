"""Wheel-rail contact mechanics: Hertz, Kalker coefficients, FASTSIM, creep force law."""
