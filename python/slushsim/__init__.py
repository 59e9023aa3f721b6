"""slushsim from Python: the sub-block – slush layers – drum model of tire
force transmission through slush, at the Rust engine's speed.

Quick start::

    import slushsim

    sc = slushsim.reference_scenario()        # docs/model.md §11, dict-like
    sc["friction"]["mu_v0"] = 0.35
    r = slushsim.run(sc, output_interval=0.01)
    r.t, r["v_9"], r["F_T"]                   # float64 NumPy arrays
    r.to_pandas()                             # the columns of timeseries.csv
    r.summary["peak_force_coefficient"]       # summary.json as a dict
    r.claims                                  # the paper's claims C1-C4
    r.save("results")                         # what `slushsim run --out results` writes
    sc["drive"]["slip_angle"] = 4.0           # a slip angle [deg]: the planar model
    slushsim.run(sc)["F_y"]                   # lateral force [N] (ISO 8855)
    slushsim.rolling(sc)["mu_bar_y"]          # per passage (rolling contact)

Also :func:`rolling` (the rolling contact and mu_bar(S_x)),
:func:`convergence` (the layer-count study), :func:`run_study` (on local
cores or any executor, e.g. a Dask cluster), :func:`calibrate` and
:func:`tire_test` (the virtual tire test and its MF 6.1 file).
Warnings about a result are :class:`SlushsimWarning` subclasses.

Every computation is the Rust library's, the same functions the ``slushsim``
command line calls; errors are :class:`ScenarioError`,
:class:`MeasurementError` (both ``ValueError``) and :class:`RunError` (a
``RuntimeError``) with the command line's messages.
"""

from ._slushsim import MeasurementError, RunError, ScenarioError, __version__
from ._scenario import Scenario, Section, reference_scenario, reference_toml
from ._run import RunResult, run
from ._study import Study, load_study, run_batch, run_study, study, study_template
from ._calibrate import Calibration, calibrate
from ._convergence import Convergence, convergence
from ._rolling import RollingResult, rolling, steady_rolling
from ._tire_test import TireTestResult, tire_test
from ._warnings import (
    CalibrationWarning,
    MeasurementWarning,
    RunWarning,
    SlushsimWarning,
    StudyWarning,
)
from ._measure import (
    Analysis,
    Measurement,
    fit_magic_formula,
    synthetic_csv,
    synthetic_measurement,
)

__all__ = [
    "Analysis",
    "Calibration",
    "CalibrationWarning",
    "MeasurementWarning",
    "Convergence",
    "RollingResult",
    "RunWarning",
    "SlushsimWarning",
    "StudyWarning",
    "convergence",
    "rolling",
    "Measurement",
    "MeasurementError",
    "RunError",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "Section",
    "Study",
    "TireTestResult",
    "__version__",
    "calibrate",
    "fit_magic_formula",
    "load_study",
    "reference_scenario",
    "reference_toml",
    "run",
    "run_batch",
    "run_study",
    "steady_rolling",
    "study",
    "study_template",
    "synthetic_csv",
    "synthetic_measurement",
    "tire_test",
]
