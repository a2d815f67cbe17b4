#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan+UBSan) and runs each for a bounded
# time on the committed seed corpus (tests/bad_inputs, workflows, tests/fuzz/regressions).
# A crash fails the script; its input is saved under build-fuzz/crashes for
# tests/fuzz/regressions/.   run_fuzzers.sh [SECONDS_PER_TARGET]
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
seconds=${1:-60}
build=$src/build-fuzz
command -v clang++ >/dev/null || { echo "SKIP: clang++ not installed"; exit 0; }
CC=clang CXX=clang++ cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDST_FUZZ=ON \
  -DDST_NATIVE=OFF -DDST_OPENMP=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target fuzz_run_text fuzz_check_file >/dev/null
corpus=$build/corpus
rm -rf "$corpus" && mkdir -p "$corpus" "$build/crashes"
cp "$src"/tests/bad_inputs/*/*.yaml "$src"/workflows/*.yaml "$corpus"/
[ -d "$src/tests/fuzz/regressions" ] && cp "$src"/tests/fuzz/regressions/* "$corpus"/ 2>/dev/null || true
for target in fuzz_run_text fuzz_check_file; do
  work=$(mktemp -d)
  cp "$corpus"/* "$work"/
  echo "fuzzing $target for ${seconds}s on $(ls "$work" | wc -l) seeds"
  # libFuzzer exits non-zero on a finding (77 crash, 70 timeout, OOM): keep going so
  # both targets run, and say what was found instead of dying on the pipe's status.
  log=$build/$target.log
  status=0
  (cd "$build/crashes" && "$build/tests/fuzz/$target" -max_total_time="$seconds" -max_len=4096 \
      -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "$work" >"$log" 2>&1) || status=$?
  tail -4 "$log"
  if [ "$status" -ne 0 ]; then
    echo "$target exited with $status:"
    grep -E "^(==[0-9]+== ERROR|SUMMARY|artifact_prefix|Base64)" "$log" || tail -20 "$log"
  fi
  rm -rf "$work"
done
if ls "$build"/crashes/crash-* "$build"/crashes/leak-* "$build"/crashes/timeout-* "$build"/crashes/oom-* \
     >/dev/null 2>&1; then
  echo "FAIL: fuzzing found inputs that crash, hang or exhaust memory; see $build/crashes:"
  for f in "$build"/crashes/*; do echo "  $(basename "$f"): $(head -c 200 "$f" | od -An -c | tr -s ' ' | head -3)"; done
  exit 1
fi
echo "ok: no crash"
