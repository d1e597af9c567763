"""Controllers (impedance/admittance and RAIC) and the one control loop shared by all backends."""
