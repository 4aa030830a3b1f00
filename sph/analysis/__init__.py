"""Statistics of time series (:mod:`~sph.analysis.statistics`), the analysis of one run
(:mod:`~sph.analysis.point`) and the paper's findings checked (:mod:`~sph.analysis.findings`)."""
