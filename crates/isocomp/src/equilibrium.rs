//! Quasi-static nonlinear equilibrium of a serial arm with joint springs under a tip wrench (seed 000 §11.2).
