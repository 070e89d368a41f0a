"""modes and simulate against `ridesweep modes --json` and `ridesweep simulate`."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import ridesweep as rs
from conftest import REPO, cli, cli_json

PAPER = REPO / "configs/paper.toml"


@pytest.mark.parametrize("controller", ["config", "passive", "sliding-mode"])
def test_modes_carry_what_modes_json_carries(controller: str) -> None:
    want = cli_json("modes", PAPER, "--json", "--controller", controller)
    got = rs.modes_report(PAPER, controller)  # type: ignore[arg-type]
    assert got == want
    df = rs.modes(PAPER, controller)  # type: ignore[arg-type]
    assert list(df["freq_hz"]) == [m["freq_hz"] for m in want["modes"]]
    assert list(df["damping_ratio"]) == [m["damping_ratio"] for m in want["modes"]]
    assert df.attrs["report"]["rk4_dt_limit_s"] == want["rk4_dt_limit_s"]
    tables = rs.modes_tables(PAPER, controller)  # type: ignore[arg-type]
    assert len(tables["eigenvalues"]) == len(want["eigenvalues"])
    # Every list of objects of the report, however deep, is a table (a new one such as
    # static loads flows through without a change here).
    assert any(k.startswith("sanity.") for k in tables)


def test_modes_of_a_stiffer_car_are_higher() -> None:
    base = rs.modes(PAPER)
    stiff = rs.modes(rs.Config.from_dict({"model": {"k_tyre": [4.0e6] * 4}}, base=PAPER))
    # Stiffer springs lower no undamped natural frequency, and the wheel-hop modes rise.
    a, b = np.sort(base["freq_hz"].to_numpy()), np.sort(stiff["freq_hz"].to_numpy())
    assert (b >= a * (1 - 1e-9)).all()
    assert (b > a * 1.1).sum() >= 4


def test_simulate_equals_the_cli(tmp_path: Path) -> None:
    cfg = tmp_path / "short.toml"
    cfg.write_text(f'base = "{PAPER}"\n[simulation]\nduration_s = 2.0\n', encoding="utf-8")
    out = cli("simulate", cfg, "--seed", "5", "--every", "4", "--out", tmp_path / "sim")
    sim = rs.simulate(cfg, seed=5, every=4)
    csv = pd.read_csv(tmp_path / "sim/history.csv")
    assert list(sim.history.columns) == list(csv.columns)
    assert sim.history.shape == csv.shape
    # The CSV holds 7 significant digits.
    np.testing.assert_allclose(sim.history.to_numpy(), csv.to_numpy(), rtol=2e-6, atol=1e-12)
    printed = dict(re.findall(r"^\s+(\w+)\s+([-\d.e+]+) (?:m/s²|rad/s²)$", out.stdout, re.M))
    assert len(printed) >= 14
    for name, value in printed.items():
        assert sim.rms[name] == pytest.approx(float(value), abs=6e-6), name
    assert sim.info["road_seed"] == 5
    assert sim.column("acc_seat").shape == (len(csv),)


def test_simulate_refuses_every_zero() -> None:
    with pytest.raises(rs.RidesweepError) as e:
        rs.simulate(PAPER, every=0)
    assert e.value.key == "every"
