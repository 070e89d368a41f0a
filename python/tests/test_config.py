"""Configs from a file, TOML text and dicts: checked by the CLI's loader, and every bad
value raised as RidesweepError naming the key (and line, where there is one)."""

from __future__ import annotations

from pathlib import Path

import pytest

import ridesweep as rs
from conftest import REPO, cli

PAPER = REPO / "configs/paper.toml"


def test_file_text_and_dict_give_the_same_model() -> None:
    a = rs.modes(PAPER)
    b = rs.modes(rs.Config.from_toml(f'base = "{PAPER}"\n'))
    c = rs.modes({"base": str(PAPER)})
    assert list(a["freq_hz"]) == list(b["freq_hz"]) == list(c["freq_hz"])


def test_bad_value_in_a_file_names_key_line_and_file(tmp_path: Path) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(f'base = "{PAPER}"\n\n[simulation]\nduration_s = 2.0\ndt_s = -1.0\n', encoding="utf-8")
    with pytest.raises(rs.RidesweepError) as e:
        rs.Config.from_file(p)
    assert e.value.key == "simulation.dt_s"
    assert e.value.line == 5
    assert e.value.file == str(p)
    assert "line 5" in str(e.value) and "simulation.dt_s" in str(e.value)
    # The same words as the CLI's error.
    err = cli("modes", p, check=False)
    assert err.returncode == 2
    assert str(e.value) in err.stderr


def test_bad_value_in_toml_text_names_key_and_line() -> None:
    text = f'base = "{PAPER}"\n[road]\nq = 1.5\n'
    with pytest.raises(rs.RidesweepError) as e:
        rs.Config.from_toml(text)
    assert (e.value.key, e.value.line) == ("road.q", 3)
    assert "<string>" in str(e.value)


def test_syntax_error_names_the_line() -> None:
    with pytest.raises(rs.RidesweepError) as e:
        rs.Config.from_toml(f'base = "{PAPER}"\n[simulation\n')
    assert e.value.line == 2


def test_dict_over_a_base_names_the_key() -> None:
    with pytest.raises(rs.RidesweepError) as e:
        rs.Config.from_dict({"simulation": {"speed_mps": -3.0}}, base=PAPER)
    assert e.value.key == "simulation.speed_mps"
    # No line: the TOML written from a dict is nothing its user saw.
    assert e.value.line is None and "line" not in str(e.value)
    assert str(e.value).startswith(str(REPO / "configs/<dict>"))
    with pytest.raises(rs.RidesweepError) as e:
        rs.Config.from_dict({"simulation": {"no_such_key": 1.0}}, base=PAPER)
    assert e.value.key is not None and "simulation" in e.value.key
    assert "no_such_key" in str(e.value)


def test_none_has_no_toml_form() -> None:
    with pytest.raises(rs.RidesweepError) as e:
        rs.Config.from_dict({"simulation": {"dt_s": None}}, base=PAPER)
    assert "simulation.dt_s" in str(e.value)


def test_overlay_replaces_values_and_keeps_the_rest() -> None:
    base = rs.Config.from_file(REPO / "configs/study_paper.toml")
    small = base.with_values({"sweep": {"instances": 3}, "simulation": {"duration_s": 1.5}})
    small.check("sweep")
    text = small.to_toml()
    assert "instances = 3" in text and "duration_s = 1.5" in text
    # An overlay of text (not a file) merges tables: the sweep's scenarios stay.
    over_text = rs.Config.from_toml(base.to_toml()).with_values({"sweep": {"instances": 2}})
    over_text.check("sweep")
    assert "passive" in over_text.text and "instances = 2" in over_text.text


def test_missing_sweep_is_said_for_a_run(tmp_path: Path) -> None:
    with pytest.raises(rs.RidesweepError) as e:
        rs.run(PAPER, out=tmp_path / "r", progress=False)
    assert e.value.key == "sweep"
    assert not (tmp_path / "r").exists()


def test_bad_arguments_are_named(tmp_path: Path, small_study: Path) -> None:
    with pytest.raises(rs.RidesweepError) as e:
        rs.run(small_study, out=tmp_path / "r", backend="quantum", progress=False)  # type: ignore[arg-type]
    assert e.value.key == "backend"
    with pytest.raises(rs.RidesweepError) as e:
        rs.run(small_study, out=tmp_path / "r", shard="3/2", progress=False)
    assert e.value.key == "shard"
    with pytest.raises(rs.RidesweepError) as e:
        rs.modes(PAPER, controller="fuzzy")  # type: ignore[arg-type]
    assert e.value.key == "controller"
    with pytest.raises(rs.RidesweepError) as e:
        rs.Config.from_file(tmp_path / "missing.toml")
    assert e.value.file == str(tmp_path / "missing.toml")
