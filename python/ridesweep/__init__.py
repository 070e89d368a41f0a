"""ridesweep from Python: Monte Carlo ride-comfort sweeps of a 7-DOF vehicle carrying a
seat and an 11-DOF seated occupant, and ISO 2631-1 evaluation of measured accelerations
on NumPy arrays.

Every function calls the same Rust code as the ``ridesweep`` command line (config
loader and errors, run, modes, simulate, iso2631, optimize); nothing of the physics or
the standard is written in Python. Units are SI throughout (m, s, kg, N; accelerations
in m/s², VDV in m/s^1.75, exposures in h).

>>> import ridesweep as rs
>>> rs.modes("configs/paper.toml")[["freq_hz", "damping_ratio", "dominant"]].head(3)
>>> r = rs.run({"base": "configs/study_paper.toml", "sweep": {"instances": 8}}, out="runs/p8")
>>> r.to_pandas().groupby("scenario")["seat.a_w"].median()
>>> rs.iso2631(accel, fs=1000.0, weighting="wk", exposure_h=8.0).channels[["a_w", "vdv"]]
"""

from ._config import Config, ConfigLike, as_config, load_config
from ._iso import Iso2631Result, iso2631
from ._model import Simulation, modes, modes_report, modes_tables, simulate
from ._native import VERSION as __version__
from ._native import RidesweepError
from ._run import Optimization, Run, open_run, optimize, run

__all__ = [
    "Config",
    "ConfigLike",
    "Iso2631Result",
    "Optimization",
    "RidesweepError",
    "Run",
    "Simulation",
    "__version__",
    "as_config",
    "iso2631",
    "load_config",
    "modes",
    "modes_report",
    "modes_tables",
    "open_run",
    "optimize",
    "run",
    "simulate",
]
