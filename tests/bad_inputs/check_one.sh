#!/usr/bin/env bash
# Runs `dst check NAME.yaml` inside the catalogue folder and expects exit code 2
# and the text of NAME.expected (a substring, including :line:col:) on stderr.
set -u
dst=$1 dir=$2 name=$3
cd "$dir" || exit 1
expected=$(cat "$name.expected")
output=$("$dst" check "$name.yaml" 2>&1)
code=$?
if [ "$code" -ne 2 ]; then
  echo "FAIL $name: exit code $code, expected 2; output: $output"
  exit 1
fi
if [[ "$output" != *"$expected"* ]]; then
  echo "FAIL $name: output does not contain the expected text"
  echo "  expected: $expected"
  echo "  got:      $output"
  exit 1
fi
echo "ok $name: $output"
