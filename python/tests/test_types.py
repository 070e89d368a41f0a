"""The type stubs and annotations hold: `mypy --strict` on the package (its annotations and
`_native.pyi`) and on the example that uses the API."""

from __future__ import annotations

import os

from conftest import REPO


def test_mypy_strict_on_the_example() -> None:
    from mypy import api

    example = REPO / "python/examples/quickstart.py"
    package = REPO / "python/ridesweep"
    out, err, status = api.run(["--strict", "--no-incremental", "--cache-dir", os.devnull, str(example), str(package)])
    assert status == 0, out + err
    assert "Success" in out
