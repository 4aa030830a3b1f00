"""Files: the contract between the stages (:mod:`~sph.data.contract`), netCDF I/O,
provenance, and the code fingerprints of the stages."""
