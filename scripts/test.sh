#!/usr/bin/env bash
# The whole accalib test suite on a fresh machine: Rust (every crate, every target, doctests)
# and then Python (its own virtual environment with maturin, numpy, pytest and mypy).
# Usage: bash scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== Rust: cargo test (workspace, all targets) =="
cargo test --workspace --all-targets --locked
echo "== Rust: doctests =="
cargo test --workspace --doc --locked

echo "== README commands, exactly as written =="
bash scripts/readme-commands.sh

if [ -f pyproject.toml ] && [ -d crates/accalib-py ]; then
  bash scripts/test-python.sh
fi
echo "== all test suites passed =="
