#!/usr/bin/env bash
# Runs the README's shell commands as written: the main job and the command-line quickstart
# (every ```sh block of README.md except the test command itself), from the repository's root.
# The README's example files under /tmp/ go to a fresh temporary directory of this run instead
# (`/tmp/` is replaced by it), so two runs at once do not collide and nothing is left behind.
set -euo pipefail
cd "$(dirname "$0")/.."
scratch=$(mktemp -d "${TMPDIR:-/tmp}/accalib-readme.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
blocks=$(awk '/^```sh$/{on=1; next} /^```$/{on=0} on' README.md | grep -v '^bash scripts/test.sh$' | sed 's/[[:space:]]*#[^"]*$//' | grep -v '^[[:space:]]*$')
echo "$blocks" | while IFS= read -r line; do
  cmd=${line//\/tmp\//$scratch/}
  echo "+ $line"
  set +e
  bash -c "$cmd" > "$scratch/command.out" 2>&1
  rc=$?
  set -e
  # `calibrate` exits 1 when a check fails; the README's examples must pass cleanly.
  if [ $rc -ne 0 ]; then
    cat "$scratch/command.out"
    echo "README command failed with exit code $rc: $line"
    exit 1
  fi
  tail -n 3 "$scratch/command.out"
done
echo "README commands: all ran"
