"""The linearised model (``ridesweep modes``) and one instance (``ridesweep simulate``)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import pandas as pd

from . import _native
from ._config import ConfigLike, as_config, errors_of

Controller = Literal["config", "passive", "sliding-mode"]


def modes_report(config: ConfigLike, controller: Controller = "config") -> dict[str, Any]:
    """The report ``ridesweep modes CONFIG --json --controller C`` prints, as a dict:
    ``modes`` (natural frequency ``freq_hz`` in Hz, ``damping_ratio`` (-), dominant DOF,
    its share, mode shape), ``eigenvalues`` (``re``, ``im`` in 1/s, frequencies in Hz,
    ``rk4_step_s`` in s), ``fastest_eigenvalue_per_s`` (1/s), ``rk4_dt_limit_s`` (s),
    ``unstable``, ``sanity`` (the parameter sanity report: static displacements in m,
    link forces in N, …), and every key the CLI's report gains later (static loads)."""
    c = as_config(config)
    with errors_of(c):
        report: dict[str, Any] = json.loads(_native.modes_json(c.text, os.fspath(c.path), controller))
    return report


def _tables(value: Any, key: str, out: dict[str, pd.DataFrame]) -> None:
    """Every list of objects inside ``value`` as a DataFrame, keyed by its dotted place."""
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        out[key] = pd.DataFrame(value)
    elif isinstance(value, dict):
        for k, v in value.items():
            _tables(v, f"{key}.{k}" if key else k, out)


def modes_tables(config: ConfigLike, controller: Controller = "config") -> dict[str, pd.DataFrame]:
    """Every table of :func:`modes_report` (each list of objects, at any depth) as a
    DataFrame keyed by its dotted name: ``"modes"``, ``"eigenvalues"``,
    ``"sanity.links"``, … — a table the CLI's report adds (e.g. static loads) appears here
    without a change to this package. Units as in :func:`modes_report`."""
    out: dict[str, pd.DataFrame] = {}
    _tables(modes_report(config, controller), "", out)
    return out


def modes(config: ConfigLike, controller: Controller = "config") -> pd.DataFrame:
    """Natural frequencies and damping of the linearised model: one row per mode with
    ``freq_hz`` (Hz), ``damping_ratio`` (-), ``dominant`` (the DOF with the largest share
    of the mode's energy), ``dominant_share`` (-) and ``shape`` (the mode shape, per DOF).
    ``df.attrs["report"]`` holds the whole :func:`modes_report` (eigenvalues, RK4 step
    limit in s, sanity report, static loads where the CLI reports them);
    :func:`modes_tables` gives each of its tables as a DataFrame."""
    report = modes_report(config, controller)
    df = pd.DataFrame(report.get("modes", []))
    df.attrs["report"] = report
    return df


@dataclass(frozen=True)
class Simulation:
    """One instance (``ridesweep simulate``)."""

    history: pd.DataFrame
    """Time histories, one row per written step, columns as history.csv's: ``t`` (s),
    ``road_1..4 [m]``, ``acc_<dof> [m/s^2]`` (``[rad/s^2]`` for pitch and roll),
    ``acc_floor [m/s^2]``, ``travel_1..4 [m]``, ``tyre_force_1..4 [N]``,
    ``actuator_force_1..4 [N]``."""
    rms: pd.Series
    """rms over the evaluation window (t ≥ ``info["metrics_start_s"]``) per channel and
    DOF, m/s² (rad/s² for pitch and roll), every step counted."""
    info: dict[str, Any] = field(default_factory=dict)
    """``road_seed``, ``c_m3`` (m³), ``speed_mps`` (m/s), ``controller``, ``steps``,
    ``dt_s`` (s), ``metrics_start_s`` (s), ``samples``, ``iri_m_per_km`` [left, right]
    (m/km), ``warnings``."""

    def column(self, name: str) -> npt.NDArray[np.float64]:
        """The history column whose name (without its unit) is ``name``, e.g. ``"acc_seat"``."""
        for c in self.history.columns:
            if str(c).split(" [")[0] == name:
                return np.asarray(self.history[c].to_numpy(), dtype=np.float64)
        raise KeyError(name)


def simulate(
    config: ConfigLike,
    seed: int = 1,
    every: int = 4,
    controller: Controller = "config",
) -> Simulation:
    """One instance of ``config`` on the road of ``seed`` (``ridesweep simulate CONFIG
    --seed S --every N``), integrated by the f64 reference path with the GIL released.
    ``every``: keep every N-th step in the history (the rms uses every step)."""
    c = as_config(config)
    with errors_of(c):
        names, data, info_json = _native.simulate(c.text, os.fspath(c.path), seed, every, controller)
    info: dict[str, Any] = json.loads(info_json)
    history = pd.DataFrame(data, columns=names)
    rms = pd.Series(info.pop("rms"), name="rms", dtype=np.float64)
    return Simulation(history=history, rms=rms, info=info)
