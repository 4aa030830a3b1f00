"""The drivers: parameters and the time step they choose, the relaxation and shear runs
and the shear wave on one run loop, their health checks, checkpoints and progress."""
