"""A campaign over the (mach, eta0) grid: its configuration checks (:mod:`~sph.campaign.config`),
the time-step check, the summaries and the figures."""
