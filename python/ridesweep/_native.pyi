"""Type stubs of the extension module ``ridesweep._native`` (PyO3). Configs travel as
their TOML text and the path that names them; results as JSON text or NumPy arrays.
The public, documented API is the ``ridesweep`` package's."""

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

VERSION: str

class RidesweepError(Exception):
    """An error ridesweep reports: a bad config (``key``, ``line``, ``file`` name it), a
    bad argument (``key`` names it), a refused output folder, a failed backend."""

    key: str | None
    """The dotted config key or the argument's name, where known."""
    line: int | None
    """The 1-based line of the key in ``file``, where known."""
    file: str | None
    """The config or input file (or folder) the error is about, where known."""

def check_config(text: str, path: str, kind: str) -> None: ...
def json_to_toml(json: str, under: str | None = None, under_path: str | None = None) -> str: ...
def absolute_base(text: str, path: str) -> str: ...
def modes_json(text: str, path: str, controller: str = "config") -> str: ...
def simulate(
    text: str, path: str, seed: int = 1, every: int = 4, controller: str = "config"
) -> tuple[list[str], npt.NDArray[np.float64], str]: ...
def iso2631(
    signal: npt.NDArray[np.float64],
    fs: float,
    names: list[str],
    weighting: str = "wk",
    exposure: str = "8h",
    start_s: float = 0.0,
    limits: str | None = None,
) -> str: ...
def run(
    text: str,
    path: str,
    out: str,
    backend: str = "auto",
    resume: bool = False,
    memory: int | None = None,
    shard: str = "1/1",
    progress: Callable[[int, int | None], None] | None = None,
) -> str: ...
def optimize(
    text: str,
    path: str,
    out: str,
    backend: str = "auto",
    resume: bool = False,
    fronts: list[str] = ...,
    progress: Callable[[int, int | None], None] | None = None,
) -> None: ...
