#!/usr/bin/env bash
# The Python side-by-side benchmark: accalib against imucal (the Ferraris six-position method).
# Creates benches/.venv-bench with imucal, numpy and pandas from the package registry and
# accalib built from this tree (release), then runs compare_imucal.py. imucal lives only in
# this environment; it is never a dependency of accalib.
# Usage: bash benches/python/run.sh [--trials N] [--json out.json]
set -euo pipefail
cd "$(dirname "$0")/../.."

VENV=benches/.venv-bench
if [ ! -x "$VENV/bin/python" ]; then
  "${PYTHON:-python3}" -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check imucal numpy pandas
MATURIN_PEP517_ARGS=--locked "$VENV/bin/python" -m pip install --quiet \
  --disable-pip-version-check --force-reinstall --no-deps .
"$VENV/bin/python" benches/python/compare_imucal.py "$@"
