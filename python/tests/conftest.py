"""Shared fixtures: the repository, the `ridesweep` binary the Python results are compared
with, and small configs (short drives, few instances) so that the suite stays cheap."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[2]


def binary() -> Path:
    """The CLI: $RIDESWEEP_BIN, else the debug binary `cargo test` builds (the profile
    scripts/test-all.sh builds the extension with), else the release one."""
    env = os.environ.get("RIDESWEEP_BIN")
    candidates = [Path(env)] if env else [REPO / "target/debug/ridesweep", REPO / "target/release/ridesweep"]
    for c in candidates:
        if c.is_file():
            return c
    raise RuntimeError(
        f"no ridesweep binary at {', '.join(map(str, candidates))}: run `cargo build` first "
        "or set RIDESWEEP_BIN (the Python results are compared with the CLI's)"
    )


def cli(*args: str | os.PathLike[str], check: bool = True) -> subprocess.CompletedProcess[str]:
    """Runs the CLI, returning its completed process (stdout, stderr as text)."""
    p = subprocess.run([str(binary()), *map(str, args)], capture_output=True, text=True, cwd=REPO)
    if check and p.returncode != 0:
        raise AssertionError(f"ridesweep {' '.join(map(str, args))} failed ({p.returncode}):\n{p.stderr}")
    return p


def cli_json(*args: str | os.PathLike[str]) -> Any:
    return json.loads(cli(*args).stdout)


# A small study: the paper's three scenarios on common roads, 2 s drives.
SMALL_STUDY = f"""
base = "{REPO / 'configs/study_paper.toml'}"

[simulation]
duration_s = 2.0

[sweep]
instances = 4
batch = 4
"""


@pytest.fixture()
def small_study(tmp_path: Path) -> Path:
    p = tmp_path / "small_study.toml"
    p.write_text(SMALL_STUDY, encoding="utf-8")
    return p
