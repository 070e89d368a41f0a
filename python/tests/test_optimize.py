"""optimize from Python against `ridesweep optimize` on a tiny design problem."""

from __future__ import annotations

from pathlib import Path

import pytest

import ridesweep as rs
from conftest import REPO, cli

TINY = f"""
base = "{REPO / 'configs/design_passive_and_controller.toml'}"

[simulation]
duration_s = 3.0
metrics_start_s = 1.0

[optimize]
population = 4
generations = 2
roads = 2
roads_max = 2
out_of_sample_roads = 4

[optimize.front]
generations = 1
out_of_sample_roads = 4
"""


def test_optimize_equals_the_cli(tmp_path: Path) -> None:
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(TINY, encoding="utf-8")
    cli("optimize", cfg, "--out", tmp_path / "cli", "--backend", "cpu", "--quiet")
    o = rs.optimize(cfg, out=tmp_path / "py", backend="cpu", progress=False)
    assert (tmp_path / "py/history.csv").read_bytes() == (tmp_path / "cli/history.csv").read_bytes()
    # An infeasible search writes no best.toml on either side (the calibrated car is
    # judged with unilateral tyres since issue 28, where this tiny search finds none).
    cli_best = tmp_path / "cli/best.toml"
    assert o.best_toml == (cli_best.read_text() if cli_best.is_file() else "")
    assert (tmp_path / "py/best.toml").is_file() == cli_best.is_file()
    assert len(o.history) == 8  # 2 generations of 4
    assert o.report_path.is_file()
    if o.best_toml:
        assert len(o.best) == 1


def test_optimize_needs_its_table(tmp_path: Path, small_study: Path) -> None:
    with pytest.raises(rs.RidesweepError) as e:
        rs.optimize(small_study, out=tmp_path / "o", backend="cpu", progress=False)
    assert e.value.key == "optimize"
