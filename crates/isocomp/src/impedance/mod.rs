//! Spatial impedance control (Fasse & Broenink 1997, seed 001).
