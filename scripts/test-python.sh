#!/usr/bin/env bash
# The Python package's tests (issue 30): builds the extension (python/) in the dev profile
# into target/, where `cargo test` compiled every dependency already, installs the wheel,
# runs the pytest suite (python/tests/, against the debug CLI `cargo test` built) and
# executes examples/notebook.ipynb, which must write its figures. Run by
# scripts/test-all.sh after `cargo test --locked`.
set -euo pipefail
cd "$(dirname "$0")/.."

python3 -m pip install -q --disable-pip-version-check -r python/requirements-test.txt

# The dev profile of python/Cargo.toml is the main crate's, and the build shares target/:
# the units whose features PyO3 does not change are not compiled again (PyO3's macros add
# features to syn, so serde_derive and what depends on it are; a clean build of the
# extension took 15 min here under a load of 8, 2 cores). Not --locked: python/Cargo.lock
# pins what it pins, and a dependency the main crate gains later resolves without a
# hand edit (commit the updated python/Cargo.lock then).
export CARGO_TARGET_DIR="$PWD/target"
wheels=target/python-wheels
rm -rf "$wheels"
mkdir -p target
start=$(date +%s)
if ! python3 -m maturin build --profile dev --manifest-path python/Cargo.toml \
  --interpreter python3 --out "$wheels" > target/python-build.log 2>&1; then
  tail -n 60 target/python-build.log; echo "python: the extension did not build"; exit 1
fi
echo "python: extension built in $(( $(date +%s) - start )) s (log: target/python-build.log)"
python3 -m pip install -q --disable-pip-version-check --force-reinstall --no-deps "$wheels"/ridesweep-*.whl

# pytest exits 5 when it collected no test: that fails here too (set -e).
RIDESWEEP_BIN="$PWD/target/debug/ridesweep" python3 -m pytest python/tests -q -p no:cacheprovider

# The notebook, top to bottom, outputs not written back; it must write its figures.
nb_out=$(mktemp -d "${TMPDIR:-/tmp}/ridesweep-notebook.XXXXXX")
RIDESWEEP_NOTEBOOK_OUT="$nb_out" python3 - <<'PY'
import time
import nbclient
import nbformat

nb = nbformat.read("examples/notebook.ipynb", as_version=4)
start = time.time()
nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                        resources={"metadata": {"path": "examples"}}).execute()
print(f"notebook: {len(nb.cells)} cells executed in {time.time() - start:.1f} s")
PY
ls "$nb_out"/*.png >/dev/null || { echo "notebook: no figure written in $nb_out"; exit 1; }
echo "notebook: figures $(cd "$nb_out" && ls *.png | tr '\n' ' ')"
rm -rf "$nb_out"
