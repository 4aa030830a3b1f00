"""Statistics of time series (:mod:`~sph.analysis.statistics`), the analysis of one run
(:mod:`~sph.analysis.point`), the test of a run to a target precision
(:mod:`~sph.analysis.precision`) and the paper's findings checked
(:mod:`~sph.analysis.findings`)."""
