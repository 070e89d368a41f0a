"""ISO 2631-1 evaluation of measured accelerations held in NumPy arrays."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import pandas as pd

from . import _native
from ._config import _arg_error, _json_default

Weighting = Literal["wk", "wd", "wf", "wc", "we", "wj", "wb"]


@dataclass(frozen=True)
class Iso2631Result:
    """What ``ridesweep iso2631 FILE --json`` reports, as tables."""

    channels: pd.DataFrame
    """One row per channel (index: its name): ``rms``, ``a_w``, ``mtvv``, ``peak`` (m/s²),
    ``vdv``, ``vdv_daily`` (m/s^1.75), ``msdv`` (m/s^1.5, Wf), ``crest_factor`` (-),
    ``comfort`` (Annex C), ``health_zone``, ``health_zone_vdv``,
    ``motion_sickness_percent`` (%), ``fdp_allowed_hours`` (h), ``fdp_limiting_band_hz``
    (Hz), ``fdp_range``, ``weighting``."""
    bands: pd.DataFrame
    """One-third-octave band rms of the unweighted signal, m/s²: rows the nominal band
    centres (Hz, as labels "1" … "80"), one column per channel."""
    eu: pd.DataFrame
    """EU Directive 2002/44/EC figures per channel: A(8) (m/s²), VDV (m/s^1.75), hours
    to the action and limit values."""
    basic_method: pd.DataFrame
    """ISO 2631-1's checks of whether a_w alone is enough, per channel."""
    sample_rate_hz: float
    """The rate used, Hz."""
    duration_s: float
    """Evaluated duration, s."""
    exposure_h: float
    """Daily exposure the assessments use, h."""
    raw: dict[str, Any]
    """The JSON object as ``ridesweep iso2631 --json`` prints it (``file`` is ``<array>``)."""


def _signal_2d(signal: Any) -> tuple[npt.NDArray[np.float64], list[str] | None]:
    """``signal`` as a 2-D float64 array (samples × channels) and the names a DataFrame
    or Series carries."""
    names: list[str] | None = None
    if isinstance(signal, pd.DataFrame):
        names = [str(c) for c in signal.columns]
    elif isinstance(signal, pd.Series):
        names = [str(signal.name) if signal.name is not None else "signal"]
    try:
        a = np.asarray(signal, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise _arg_error("signal", f"is not an array of numbers (m/s²): {e}") from None
    if a.ndim == 1:
        a = a[:, np.newaxis]
    if a.ndim != 2:
        raise _arg_error(
            "signal",
            f"has shape {a.shape}: give a 1-D array (one channel) or a 2-D array of "
            "samples × channels (one column per axis)",
        )
    return a, names


def iso2631(
    signal: npt.ArrayLike,
    fs: float,
    weighting: Weighting = "wk",
    exposure_h: float = 8.0,
    *,
    names: Sequence[str] | None = None,
    start_s: float = 0.0,
    limits: Mapping[str, Any] | None = None,
) -> Iso2631Result:
    """ISO 2631-1 evaluation of accelerations (``ridesweep iso2631`` on an array).

    ``signal``: m/s², a 1-D array (one channel) or 2-D samples × channels (one column per
    axis; a DataFrame's columns name the channels), uniformly sampled at ``fs`` Hz
    (≥ 250 Hz for the 80 Hz band). ``weighting`` for a_w, VDV, MTVV and peak: ``wk``
    (z, seated), ``wd`` (x, y), ``wc``, ``we``, ``wj``, ``wb``, ``wf``; MSDV always uses
    Wf. ``exposure_h``: the daily exposure the record stands for, h (1 s … 24 h): scales
    VDV and MSDV to the day and sets the health zone. ``start_s``: samples before it (s
    after the first) only settle the filters. ``limits``: assessment thresholds
    overriding the built-in ones (keys of ``[assessment.limits]``).

    The numbers are those of ``ridesweep iso2631`` on the same data written as CSV (the
    same evaluator and assessment code). Raises :class:`RidesweepError` naming the
    argument for NaN or infinite samples, a wrong shape, an empty signal, ``fs`` ≤ 0.
    """
    a, frame_names = _signal_2d(signal)
    if names is not None:
        chosen = [str(n) for n in names]
    elif frame_names is not None:
        chosen = frame_names
    else:
        chosen = ["signal"] if a.shape[1] == 1 else [f"ch{i + 1}" for i in range(a.shape[1])]
    if isinstance(fs, bool) or not isinstance(fs, (int, float, np.integer, np.floating)):
        raise _arg_error("fs", f"{fs!r} is not a sampling rate in Hz")
    if isinstance(exposure_h, bool) or not isinstance(exposure_h, (int, float, np.integer, np.floating)):
        raise _arg_error("exposure_h", f"{exposure_h!r} is not a number of hours")
    e = float(exposure_h)
    if not math.isfinite(e) or e <= 0:
        raise _arg_error("exposure_h", f"{e} h: give a daily exposure of 1 s to 24 h")
    limits_toml = None
    if limits is not None:
        limits_toml = _native.json_to_toml(json.dumps(dict(limits), default=_json_default))
    raw: dict[str, Any] = json.loads(
        _native.iso2631(a, float(fs), chosen, weighting, f"{e!r}h", float(start_s), limits_toml)
    )
    return _result(raw)


def _result(raw: dict[str, Any]) -> Iso2631Result:
    """The JSON report as tables."""
    rows = []
    for c in raw["channels"]:
        r = {k: v for k, v in c.items() if k not in ("bands", "basic_method")}
        rows.append(r)
    channels = pd.DataFrame(rows).set_index("name")
    bands = pd.DataFrame({c["name"]: pd.Series(c["bands"]) for c in raw["channels"]})
    bands.index.name = "band_hz"
    basic = pd.DataFrame([dict(c["basic_method"], name=c["name"]) for c in raw["channels"]]).set_index("name")
    eu = pd.DataFrame(raw.get("eu_directive_2002_44", []))
    if "name" in eu.columns:
        eu = eu.set_index("name")
    return Iso2631Result(
        channels=channels,
        bands=bands,
        eu=eu,
        basic_method=basic,
        sample_rate_hz=float(raw["sample_rate_hz"]),
        duration_s=float(raw["duration_s"]),
        exposure_h=float(raw["exposure_h"]),
        raw=raw,
    )
