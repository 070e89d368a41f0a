#!/usr/bin/env bash
# Every test of the project, the README's test command: the Rust suite (`cargo test
# --locked`: unit, integration, doc tests and the hostile-input fuzz suite), then the
# Python package's (scripts/test-python.sh: pytest and the notebook). .ci/run calls this.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --locked
bash scripts/test-python.sh
