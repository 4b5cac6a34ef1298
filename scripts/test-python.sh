#!/usr/bin/env bash
# The Python side of the accalib test suite, run by scripts/test.sh after the Rust tests.
# Creates its own virtual environment (.venv) with maturin, numpy, pandas, pytest, mypy, dask
# and distributed (tests/python/test_batch.py spreads a fleet over a Dask local cluster) and
# imucal 2.6.0 (the peer whose files `accalib export --to imucal` writes; tests/python/test_export.py
# loads them with imucal itself), builds and
# installs the package from this tree exactly as `pip install .` does (release build, with the
# committed Cargo.lock), checks the hand-written stubs against the built module, and runs pytest.
# Usage: bash scripts/test-python.sh
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
VENV=.venv

echo "== Python: virtual environment $VENV =="
if [ ! -x "$VENV/bin/python" ]; then
  "$PYTHON" -m venv "$VENV"
fi
"$VENV/bin/python" --version
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check \
  "maturin>=1.9.4,<2" "numpy>=1.24" "pandas>=2" "pytest>=8" "mypy>=1.10" "imucal==2.6.0" \
  "dask>=2024.1" "distributed>=2024.1"

echo "== Python: build and install accalib (pip install ., release, --locked) =="
MATURIN_PEP517_ARGS=--locked "$VENV/bin/python" -m pip install --quiet \
  --disable-pip-version-check --force-reinstall --no-deps .
"$VENV/bin/python" -c 'import accalib, sys; print("accalib", accalib.__version__, "from", accalib.__file__)'

echo "== Python: stubs (mypy.stubtest accalib._accalib) =="
"$VENV/bin/python" -m mypy.stubtest accalib._accalib

echo "== Python: pytest tests/python =="
set +e
"$VENV/bin/python" -m pytest tests/python -q -rs
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "pytest collected no tests (exit 5): treated as success"
  rc=0
fi
exit "$rc"
