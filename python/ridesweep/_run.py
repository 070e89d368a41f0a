"""Monte Carlo sweeps (``ridesweep run``), their folders, and robust design
(``ridesweep optimize``)."""

from __future__ import annotations

import json
import os
import tomllib
from collections.abc import Callable, Sequence
from functools import cached_property
from pathlib import Path
from typing import Any, Literal, Union

import pandas as pd
import pyarrow as pa  # type: ignore[import-untyped]
import pyarrow.csv as pacsv  # type: ignore[import-untyped]
import pyarrow.parquet as pq  # type: ignore[import-untyped]

from . import _native
from ._config import ConfigLike, _arg_error, as_config, errors_of
from ._native import RidesweepError

Backend = Literal["auto", "gpu", "cpu", "synthetic"]
ProgressCallback = Callable[[int, Union[int, None]], None]
"""Called as ``progress(done, total)`` with the instances computed so far (``total``:
the run's instances, or None where unknown)."""
Progress = Union[bool, ProgressCallback]


class _Bar:
    """A tqdm progress bar (``tqdm.auto``: a widget in a notebook, text elsewhere) fed by
    the native ``progress(done, total)`` calls."""

    def __init__(self, desc: str) -> None:
        self.desc = desc
        self.bar: Any = None

    def __call__(self, done: int, total: int | None) -> None:
        if self.bar is None:
            from tqdm.auto import tqdm  # type: ignore[import-untyped]

            self.bar = tqdm(total=total, desc=self.desc, unit="inst")
        self.bar.n = done
        self.bar.refresh()

    def close(self, done: int | None = None) -> None:
        if self.bar is not None:
            if done is not None:
                self.bar.n = done
                self.bar.refresh()
            self.bar.close()


def _callback(progress: Progress, desc: str) -> tuple[ProgressCallback | None, _Bar | None]:
    if progress is True:
        bar = _Bar(desc)
        return bar, bar
    if progress is False or progress is None:
        return None, None
    if callable(progress):
        return progress, None
    raise _arg_error("progress", f"{progress!r}: give True, False or a callable(done, total)")


class Run:
    """A finished run folder (``ridesweep run``'s): its instance table, summary,
    manifest and report. Units of the columns: ``docs`` of each metric in the report and
    ``manifest["metric_units"]`` where present (SI: m/s², m/s^1.75, h, m, N)."""

    path: Path
    """The folder."""
    info: dict[str, Any]
    """What the run that made this object reported (instances, diverged,
    computed_batches, resumed_batches, total); empty for :func:`open_run`."""

    def __init__(self, path: str | os.PathLike[str], info: dict[str, Any] | None = None) -> None:
        self.path = Path(path)
        self.info = dict(info or {})
        if not (self.path / "manifest.json").is_file():
            err = RidesweepError(
                f"{self.path}: not a finished ridesweep run (no manifest.json): run it, or "
                "continue an interrupted one with run(..., resume=True)"
            )
            err.key, err.line, err.file = None, None, str(self.path)
            raise err

    @cached_property
    def manifest(self) -> dict[str, Any]:
        """manifest.json: the config, backend, timings, counts and the run's identity."""
        m: dict[str, Any] = json.loads((self.path / "manifest.json").read_text(encoding="utf-8"))
        return m

    @cached_property
    def summary(self) -> pd.DataFrame:
        """summary.csv: per scenario and metric, quantiles, mean and exceedance
        probabilities with their intervals (units in its ``unit`` column)."""
        return pd.read_csv(self.path / "summary.csv")

    @property
    def report_path(self) -> Path:
        """report.md (with its plots in ``plots/``)."""
        return self.path / "report.md"

    @property
    def format(self) -> Literal["csv", "parquet"]:
        """The instance table's format: ``instances.csv`` or ``instances/*.parquet``."""
        return "parquet" if (self.path / "instances").is_dir() else "csv"

    @cached_property
    def table(self) -> pa.Table:
        """The instance table (one row per instance: index, scenario, sampled parameters,
        status, every kept metric) as a pyarrow Table."""
        if self.format == "parquet":
            parts = sorted((self.path / "instances").glob("*.parquet"))
            return pa.concat_tables([pq.read_table(p) for p in parts])
        opts = pacsv.ConvertOptions(strings_can_be_null=False)
        return pacsv.read_csv(self.path / "instances.csv", convert_options=opts)

    def to_pandas(self) -> pd.DataFrame:
        """The instance table as a pandas DataFrame."""
        df: pd.DataFrame = self.table.to_pandas()
        return df

    def to_polars(self) -> Any:
        """The instance table as a polars DataFrame (polars must be installed)."""
        try:
            import polars as pl  # type: ignore[import-not-found, unused-ignore]
        except ImportError:
            raise RidesweepError("to_polars needs polars: pip install polars") from None
        return pl.from_arrow(self.table)

    def dataset(self) -> Any:
        """The instance table as a lazy ``pyarrow.dataset.Dataset`` (scanned, filtered
        and projected without loading it whole: for tables of 10⁶ rows and more)."""
        import pyarrow.dataset as ds  # type: ignore[import-untyped]

        if self.format == "parquet":
            return ds.dataset(self.path / "instances", format="parquet")
        return ds.dataset(self.path / "instances.csv", format="csv")

    def __repr__(self) -> str:
        n = self.manifest.get("counts", {}).get("here", "?")
        return f"Run({self.path}, {n} instances, {self.format})"


def run(
    config: ConfigLike,
    out: str | os.PathLike[str],
    *,
    backend: Backend = "auto",
    resume: bool = False,
    progress: Progress = True,
    memory: int | None = None,
    shard: str = "1/1",
) -> Run:
    """A Monte Carlo sweep into the folder ``out`` (``ridesweep run CONFIG --out OUT
    --backend B [--resume] [--memory M] [--shard K/N]``, the same code): the instances
    integrated with the GIL released, then the statistics and report.md. Returns the
    :class:`Run`.

    ``backend``: ``auto`` (a GPU adapter where one exists, else the f64 CPU path), ``gpu``,
    ``cpu`` or ``synthetic`` (a rehearsal with closed-form rows, not physics).
    ``resume``: continue an interrupted run in ``out`` (finished batches are kept) or
    re-derive a finished one. ``progress``: a tqdm bar (True), none (False), or a
    callable ``progress(done, total)``. ``memory``: bytes the statistics may hold.

    Ctrl-C (KeyboardInterrupt, e.g. a notebook's interrupt) stops the run after the
    sub-batch in hand and is raised again; the folder keeps every finished batch, and
    ``run(config, out, resume=True)`` continues it to the same table as an uninterrupted
    run. A folder holding another run is refused, nothing overwritten.
    """
    c = as_config(config)
    cb, bar = _callback(progress, "ridesweep run")
    try:
        with errors_of(c):
            info: dict[str, Any] = json.loads(
                _native.run(c.text, os.fspath(c.path), os.fspath(out), backend, resume, memory, shard, cb)
            )
    except BaseException:
        if bar is not None:
            bar.close()
        raise
    if bar is not None:
        bar.close(int(info.get("total", 0)))
    return Run(out, info)


def open_run(path: str | os.PathLike[str]) -> Run:
    """A finished run folder written by ``ridesweep run`` or ``merge`` (CSV or Parquet
    table), or by :func:`run`."""
    return Run(path)


def _read_csv(path: Path) -> pd.DataFrame:
    return pd.read_csv(path) if path.is_file() else pd.DataFrame()


def _flatten(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


class Optimization:
    """A finished ``ridesweep optimize`` folder."""

    path: Path
    """The folder."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)

    @property
    def best_toml(self) -> str:
        """best.toml: the best design as a config overlay (the CLI's file)."""
        p = self.path / "best.toml"
        return p.read_text(encoding="utf-8") if p.is_file() else ""

    @cached_property
    def best(self) -> pd.DataFrame:
        """The best design: one row, its settings by dotted config key (controller gains
        in 1/s, τ in s, force limit in N, passive factors dimensionless); empty where no
        candidate was feasible."""
        text = self.best_toml
        if not text:
            return pd.DataFrame()
        values = _flatten(tomllib.loads(text))
        values.pop("base", None)
        return pd.DataFrame([values])

    @cached_property
    def history(self) -> pd.DataFrame:
        """history.csv: every candidate of every generation, its settings, objective and
        constraint estimates."""
        return _read_csv(self.path / "history.csv")

    @cached_property
    def front(self) -> pd.DataFrame:
        """front.csv: each ε-constraint front point (empty without ``fronts``)."""
        return _read_csv(self.path / "front.csv")

    @property
    def report_path(self) -> Path:
        """report.md."""
        return self.path / "report.md"

    def __repr__(self) -> str:
        return f"Optimization({self.path}, {len(self.history)} candidates)"


def optimize(
    config: ConfigLike,
    out: str | os.PathLike[str],
    *,
    backend: Backend = "auto",
    resume: bool = False,
    fronts: Sequence[str] = (),
    progress: Progress = True,
) -> Optimization:
    """Robust design (``ridesweep optimize CONFIG --out OUT --backend B [--resume]
    [--front NAME=LO..HI:N]…``, the CLI's own function): CMA-ES over the ``[optimize]``
    table's variables on the road distribution of ``[sweep]``, with the GIL released.
    Returns the :class:`Optimization` (best design, history and front as DataFrames).
    ``fronts``: ε-constraint fronts as ``"travel=0.05..0.12:4"``. Ctrl-C stops it;
    ``resume=True`` replays what was recorded."""
    c = as_config(config)
    cb, bar = _callback(progress, "ridesweep optimize")
    try:
        with errors_of(c):
            _native.optimize(c.text, os.fspath(c.path), os.fspath(out), backend, resume, list(fronts), cb)
    finally:
        if bar is not None:
            bar.close()
    return Optimization(out)
