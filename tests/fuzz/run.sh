#!/usr/bin/env bash
# Run fuzz targets one after another (nightly toolchain, cargo-fuzz), each for SECONDS
# (default 600) on one core, seeding its corpus from seeds/TARGET, then minimise the corpus.
# Usage: bash tests/fuzz/run.sh [SECONDS] TARGET...
# FUZZ_FLAGS adds libFuzzer flags (the mcap target runs with -malloc_limit_mb=8192: the mcap crate
# reserves the length a string declares before reading it, virtual memory it never touches; the
# resident memory stays bounded by -rss_limit_mb).
# Logs go to tests/fuzz/logs/TARGET.log (not committed); the corpus to tests/fuzz/corpus/TARGET.
set -uo pipefail
cd "$(dirname "$0")/../.."
secs=${1:-600}
shift
mkdir -p tests/fuzz/logs
for t in "$@"; do
  corpus=tests/fuzz/corpus/$t
  mkdir -p "$corpus"
  cp -n tests/fuzz/seeds/"$t"/* "$corpus"/ 2>/dev/null || true
  start=$(date +%s)
  nice -n 10 cargo +nightly fuzz run --fuzz-dir tests/fuzz -O "$t" "$corpus" -- \
    -max_total_time="$secs" -jobs=1 -workers=1 -max_len=65536 -rss_limit_mb=2048 ${FUZZ_FLAGS:-} \
    > tests/fuzz/logs/"$t".log 2>&1
  rc=$?
  end=$(date +%s)
  # libFuzzer's own log (with -jobs it writes fuzz-0.log in the working directory).
  [ -f fuzz-0.log ] && mv fuzz-0.log tests/fuzz/logs/"$t".fuzz.log
  echo "$t: exit $rc after $((end - start)) s" >> tests/fuzz/logs/summary.txt
  grep -hE "^#[0-9]+.*DONE|Done [0-9]+ runs|crash-|panicked" tests/fuzz/logs/"$t".log tests/fuzz/logs/"$t".fuzz.log 2>/dev/null | sort -u | tail -4 >> tests/fuzz/logs/summary.txt
  # Minimise the corpus in place.
  # (With the same limits and FUZZ_FLAGS as the run: the mcap target's -malloc_limit_mb.)
  nice -n 10 cargo +nightly fuzz cmin --fuzz-dir tests/fuzz -O "$t" "$corpus" -- \
    -max_len=65536 -rss_limit_mb=2048 ${FUZZ_FLAGS:-} > tests/fuzz/logs/"$t".cmin.log 2>&1 || true
  echo "$t: corpus $(ls "$corpus" | wc -l) files after cmin" >> tests/fuzz/logs/summary.txt
done
