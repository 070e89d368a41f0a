"""iso2631 on NumPy arrays: the CLI's numbers on the same data as CSV, ISO 2631-1 Table 3
and ISO 8041-style check values through the evaluator, and bad arrays refused by name."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ridesweep as rs
from conftest import cli_json

FS = 500.0


def record(n: int = 8000, seed: int = 3) -> np.ndarray:
    """Two channels (16 s at 500 Hz): broadband noise plus a 4 Hz tone, m/s²."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    z = 0.4 * rng.standard_normal(n) + 0.6 * np.sin(2 * np.pi * 4.0 * t)
    x = 0.2 * rng.standard_normal(n) + 0.3 * np.sin(2 * np.pi * 1.6 * t + 0.3)
    return np.column_stack([z, x])


def write_csv(path: Path, a: np.ndarray, names: list[str]) -> None:
    t = np.arange(a.shape[0]) / FS
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(["t"] + names) + "\n")
        for k in range(a.shape[0]):
            f.write(",".join(repr(float(v)) for v in (t[k], *a[k])) + "\n")


def assert_same(py: Any, cli: Any, where: str = "") -> int:
    """Every number equal within 1e-9 relative (the CLI fits fs from the text of `t`),
    every string equal; returns how many numbers were compared."""
    if isinstance(cli, dict):
        assert set(py) == set(cli), where
        return sum(assert_same(py[k], cli[k], f"{where}.{k}") for k in cli)
    if isinstance(cli, list):
        assert len(py) == len(cli), where
        return sum(assert_same(p, c, f"{where}[{i}]") for i, (p, c) in enumerate(zip(py, cli)))
    if isinstance(cli, float) and not isinstance(cli, bool):
        assert py == pytest.approx(cli, rel=1e-9, abs=1e-300), where
        return 1
    assert py == cli, where
    return 0


@pytest.mark.parametrize(("weighting", "exposure_h", "cli_exposure"), [("wk", 8.0, "8h"), ("wd", 2.5, "150min")])
def test_arrays_equal_the_cli_on_the_same_csv(tmp_path: Path, weighting: str, exposure_h: float, cli_exposure: str) -> None:
    a = record()
    names = ["seat_z", "seat_x"]
    csv = tmp_path / "rec.csv"
    write_csv(csv, a, names)
    want = cli_json("iso2631", csv, "--weighting", weighting, "--exposure", cli_exposure, "--json")
    got = rs.iso2631(a, FS, weighting, exposure_h, names=names)  # type: ignore[arg-type]
    want["file"] = got.raw["file"] = "-"
    compared = assert_same(got.raw, want)
    assert compared >= 80  # every channel's metrics, its 20 bands, the EU figures
    assert got.channels.loc["seat_z", "a_w"] == pytest.approx(want["channels"][0]["a_w"], rel=1e-9)
    assert got.bands.shape == (20, 2)


def test_one_dimensional_signal_is_one_channel() -> None:
    a = record()
    one = rs.iso2631(a[:, 0], FS)
    two = rs.iso2631(a, FS)
    assert one.channels["a_w"].iloc[0] == two.channels["a_w"].iloc[0]
    assert list(one.channels.index) == ["signal"]


# ISO 2631-1 Table 3, Wk, at exact one-third-octave frequencies 10^(n/10) Hz: factor × 1000.
TABLE3_WK = {1.0: 482, 2.0: 531, 4.0: 967, 5.0: 1039, 8.0: 1036, 10.0: 988, 16.0: 768, 31.6: 405, 63.1: 186}


@pytest.mark.parametrize(("f", "factor"), sorted(TABLE3_WK.items()))
def test_wk_of_a_sine_follows_table_3(f: float, factor: int) -> None:
    fs = 2000.0
    n = int(30 * fs)
    f_exact = 10 ** (round(10 * math.log10(f)) / 10)
    s = np.sin(2 * np.pi * f_exact * np.arange(n) / fs)
    r = rs.iso2631(s, fs, "wk", start_s=10.0).channels.iloc[0]
    ratio = r["a_w"] / r["rms"]
    assert ratio == pytest.approx(factor / 1000, rel=0.03), f"{f} Hz"


def test_iso8041_check_values_at_100_rad_s() -> None:
    # |W(100 rad/s)| of ISO 8041's check table: Wk 0.7718, Wd 0.1261.
    fs = 2000.0
    f = 100 / (2 * np.pi)
    s = np.sin(2 * np.pi * f * np.arange(int(30 * fs)) / fs)
    for w, expected in [("wk", 0.7718), ("wd", 0.1261)]:
        r = rs.iso2631(s, fs, w, start_s=10.0).channels.iloc[0]  # type: ignore[arg-type]
        assert r["a_w"] / r["rms"] == pytest.approx(expected, rel=0.02), w


@pytest.mark.parametrize(
    ("kwargs", "key"),
    [
        ({"signal": np.array([0.1, np.nan, 0.2] * 400)}, "signal"),
        ({"signal": np.array([0.1, np.inf] * 600)}, "signal"),
        ({"signal": np.zeros((10, 2, 2))}, "signal"),
        ({"signal": np.zeros((0, 2))}, "signal"),
        ({"signal": np.zeros(0)}, "signal"),
        ({"signal": np.zeros((1000, 0))}, "signal"),
        ({"signal": [["a", "b"]]}, "signal"),
        ({"fs": 0.0}, "fs"),
        ({"fs": -500.0}, "fs"),
        ({"fs": float("nan")}, "fs"),
        ({"fs": 100.0}, "fs"),
        ({"exposure_h": 0.0}, "exposure_h"),
        ({"exposure_h": 30.0}, "exposure_h"),
        ({"weighting": "wq"}, "weighting"),
        ({"names": ["a", "b", "c"]}, "names"),
        ({"limits": {"health_lower_8h_ms2": -1.0}}, "limits.health_lower_8h_ms2"),
    ],
)
def test_bad_input_is_refused_by_name(kwargs: dict[str, Any], key: str) -> None:
    args: dict[str, Any] = {"signal": record(2000), "fs": FS}
    args.update(kwargs)
    with pytest.raises(rs.RidesweepError) as e:
        rs.iso2631(**args)
    assert e.value.key == key, str(e.value)
    assert key.split(".")[0] in str(e.value)
