"""The README's ten-line example, checked by `mypy --strict` (python/tests/test_types.py).
Run from the repository root: python python/examples/quickstart.py"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

import ridesweep as rs


def main(out: Path) -> pd.Series:
    modes = rs.modes("configs/paper.toml")
    print(modes[["freq_hz", "damping_ratio", "dominant"]].head(3))
    study = rs.load_config("configs/study_paper.toml", sweep={"instances": 8}, simulation={"duration_s": 2.0})
    run = rs.run(study, out=out / "paper", backend="cpu", progress=False)
    a_w: pd.Series = run.to_pandas().groupby("scenario")["seat.a_w"].median()
    print(a_w)
    sim = rs.simulate("configs/paper.toml", seed=1, every=1)
    seat = sim.column("acc_seat")
    iso = rs.iso2631(seat, fs=1.0 / sim.info["dt_s"], weighting="wk", exposure_h=8.0)
    print(iso.channels[["a_w", "vdv", "health_zone"]])
    try:
        rs.iso2631(np.full(1000, np.nan), fs=1000.0)
    except rs.RidesweepError as e:
        print("refused:", e.key)
    return a_w


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as d:
        main(Path(d))
