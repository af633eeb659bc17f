"""Parameter studies: one scenario assessed for many body sizes, optionally over a sweep.

Bodies come from populations and manikin families; a sweep is a grid of scenario parameters
(panel height, clip force, table height). See ``docs/studies.md``.
"""

from dhm.study.population import Body, family, parse_population, percentile_body
from dhm.study.run import StudyResult, dask_executor, run_study
from dhm.study.sweep import PARAMETERS, SweepPoint, parse_sweep, sweep_grid

__all__ = ["PARAMETERS", "Body", "StudyResult", "SweepPoint", "dask_executor", "family",
           "parse_population", "parse_sweep", "percentile_body", "run_study", "sweep_grid"]
