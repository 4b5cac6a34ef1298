#!/usr/bin/env bash
# Runs the README's shell commands exactly as written: the main job and the command-line
# quickstart (every ```sh block of README.md except the test command itself).
set -euo pipefail
cd "$(dirname "$0")/.."
blocks=$(awk '/^```sh$/{on=1; next} /^```$/{on=0} on' README.md | grep -v '^bash scripts/test.sh$' | sed 's/[[:space:]]*#[^"]*$//' | grep -v '^[[:space:]]*$')
echo "$blocks" | while IFS= read -r cmd; do
  echo "+ $cmd"
  set +e
  bash -c "$cmd" > /tmp/readme-cmd.out 2>&1
  rc=$?
  set -e
  # `calibrate` exits 1 when a check fails; the README's examples must pass cleanly.
  if [ $rc -ne 0 ]; then
    cat /tmp/readme-cmd.out
    echo "README command failed with exit code $rc: $cmd"
    exit 1
  fi
  tail -n 3 /tmp/readme-cmd.out
done
echo "README commands: all ran"
