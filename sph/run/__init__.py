"""The drivers: parameters, the relaxation and shear runs, the shear wave, their health
checks, checkpoints and progress."""
