"""run from Python against `ridesweep run`: the same table cell for cell, open_run on the
CLI's CSV and Parquet folders, and Ctrl-C (a KeyboardInterrupt from a signal) followed
by resume=True giving the uninterrupted table."""

from __future__ import annotations

import signal
from pathlib import Path

import pyarrow as pa
import pytest

import ridesweep as rs
from conftest import REPO, cli


def test_python_run_equals_the_cli_run_cell_for_cell(tmp_path: Path, small_study: Path) -> None:
    cli("run", small_study, "--out", tmp_path / "cli", "--backend", "cpu", "--quiet")
    seen: list[tuple[int, int | None]] = []
    r = rs.run(small_study, out=tmp_path / "py", backend="cpu", progress=lambda d, t: seen.append((d, t)))
    # 4 roads × 3 scenarios.
    assert r.info["instances"] == 12 and r.info["total"] == 12
    assert seen and all(t == 12 for _, t in seen) and max(d for d, _ in seen) <= 12
    want = (tmp_path / "cli/instances.csv").read_bytes()
    assert (tmp_path / "py/instances.csv").read_bytes() == want
    assert (tmp_path / "py/summary.csv").read_bytes() == (tmp_path / "cli/summary.csv").read_bytes()
    cli_run = rs.open_run(tmp_path / "cli")
    assert r.table.equals(cli_run.table)
    assert r.table.num_rows == 12
    df = r.to_pandas()
    assert set(df["scenario"]) == {"passive", "smc", "smc_tau005"}
    assert (df["seat.a_w"] > 0).all()
    assert r.report_path.is_file()
    assert r.manifest["counts"]["here"] == 12 and r.manifest["counts"]["diverged"] == 0
    assert r.manifest["config_hash"] == cli_run.manifest["config_hash"]
    assert r.manifest["backends"] == cli_run.manifest["backends"]
    assert not r.summary.empty


def test_a_config_as_a_dict_runs_the_same_instances(tmp_path: Path, small_study: Path) -> None:
    a = rs.run(small_study, out=tmp_path / "file", backend="cpu", progress=False)
    over = {"sweep": {"instances": 4, "batch": 4}, "simulation": {"duration_s": 2.0}}
    cfg = rs.Config.from_dict(over, base=REPO / "configs/study_paper.toml")
    b = rs.run(cfg, out=tmp_path / "dict", backend="cpu", progress=False)
    assert a.table.equals(b.table)


def test_open_run_reads_a_parquet_folder(tmp_path: Path, small_study: Path) -> None:
    pq_cfg = tmp_path / "pq.toml"
    pq_cfg.write_text(small_study.read_text() + '\n[sweep.output]\nformat = "parquet"\n', encoding="utf-8")
    cli("run", small_study, "--out", tmp_path / "csv", "--backend", "cpu", "--quiet")
    cli("run", pq_cfg, "--out", tmp_path / "pq", "--backend", "cpu", "--quiet")
    a, b = rs.open_run(tmp_path / "csv"), rs.open_run(tmp_path / "pq")
    assert (a.format, b.format) == ("csv", "parquet")
    assert b.table.num_rows == 12
    assert b.dataset().to_table().num_rows == 12 and a.dataset().count_rows() == 12
    assert repr(b).endswith("12 instances, parquet)")
    for col in ["index", "seat.a_w", "seat.vdv", "pelvis.fdp_hours"]:
        x = a.table.column(col).to_pylist()
        y = b.table.column(col).to_pylist()
        assert x == y, col


def test_open_run_refuses_a_folder_without_a_run(tmp_path: Path) -> None:
    with pytest.raises(rs.RidesweepError) as e:
        rs.open_run(tmp_path)
    assert e.value.file == str(tmp_path)


def test_a_folder_holding_another_run_is_refused(tmp_path: Path, small_study: Path) -> None:
    rs.run(small_study, out=tmp_path / "r", backend="cpu", progress=False)
    before = (tmp_path / "r/instances.csv").read_bytes()
    other = rs.Config.from_file(small_study).with_values({"sweep": {"seed": 7}})
    with pytest.raises(rs.RidesweepError) as e:
        rs.run(other, out=tmp_path / "r", backend="cpu", progress=False)
    assert "nothing was overwritten" in str(e.value)
    assert (tmp_path / "r/instances.csv").read_bytes() == before


def test_ctrl_c_then_resume_gives_the_uninterrupted_table(tmp_path: Path) -> None:
    # 40 batches of 3 instances: the interrupt lands after the first and well before the last.
    cfg = rs.Config.from_dict(
        {"simulation": {"duration_s": 2.0}, "sweep": {"instances": 40, "batch": 3}},
        base=REPO / "configs/study_paper.toml",
    )
    reference = rs.run(cfg, out=tmp_path / "whole", backend="cpu", progress=False)
    sent = []

    def interrupt_after_first_batches(done: int, total: int | None) -> None:
        if done >= 6 and not sent:
            sent.append(done)
            # SIGINT to this thread (the main one, where Python handles signals), through the
            # real handler, handled before raise_signal returns: os.kill(getpid()) may land on
            # a worker thread, and once in CI the run then finished without a KeyboardInterrupt.
            signal.raise_signal(signal.SIGINT)

    # Python keeps SIGINT ignored when it starts with it ignored (a background job of a
    # non-interactive shell): Ctrl-C's handler is set here so that the test does not depend on it.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            rs.run(cfg, out=tmp_path / "cut", backend="cpu", progress=interrupt_after_first_batches)
    finally:
        signal.signal(signal.SIGINT, previous)
    cut = tmp_path / "cut"
    assert sent
    assert not (cut / "manifest.json").exists()
    parts = sorted((cut / "parts").glob("part-*.csv"))
    assert 2 <= len(parts) < 40, len(parts)
    resumed = rs.run(cfg, out=cut, backend="cpu", resume=True, progress=False)
    assert resumed.info["resumed_batches"] == len(parts)
    assert resumed.info["computed_batches"] == 40 - len(parts)
    assert resumed.table.equals(reference.table)
    assert (cut / "instances.csv").read_bytes() == (tmp_path / "whole/instances.csv").read_bytes()


def test_to_polars_when_installed(tmp_path: Path, small_study: Path) -> None:
    r = rs.run(small_study, out=tmp_path / "r", backend="synthetic", progress=False)
    assert isinstance(r.table, pa.Table)
    try:
        import polars  # noqa: F401
    except ImportError:
        with pytest.raises(rs.RidesweepError, match="polars"):
            r.to_polars()
    else:
        assert r.to_polars().height == 12


def test_the_gil_is_released_while_it_integrates(tmp_path: Path) -> None:
    import threading
    import time

    cfg = rs.Config.from_dict(
        {"simulation": {"duration_s": 2.0}, "sweep": {"instances": 30, "batch": 30}},
        base=REPO / "configs/study_paper.toml",
    )
    done: list[rs.Run] = []
    worker = threading.Thread(target=lambda: done.append(rs.run(cfg, out=tmp_path / "r", backend="cpu", progress=False)))
    ticks = [time.perf_counter()]
    worker.start()
    while worker.is_alive():
        x = 0
        for i in range(20000):  # pure Python: runs only while this thread holds the GIL
            x += i
        ticks.append(time.perf_counter())
    worker.join()
    assert done and done[0].table.num_rows == 90
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    # The run took most of a second or more; Python ran beside it all along.
    assert ticks[-1] - ticks[0] > 0.5 and len(gaps) > 50
    assert max(gaps) < min(1.0, 0.5 * (ticks[-1] - ticks[0])), max(gaps)
