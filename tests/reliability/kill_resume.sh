#!/usr/bin/env bash
# A run killed with SIGKILL at random moments (at least 10 times) and resumed each
# time ends with exactly the same summary as an uninterrupted run; SIGTERM writes
# a checkpoint and exits with code 3.
#   kill_resume.sh DST
set -euo pipefail
dst=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/run.yaml" <<'YAML'
system: {n: 160, lx: 14, seed: 11}
friction: {model: clm, fcl: 0.1}
control: {mode: pressure, J: 1.0e-2}
run: {strain: 2.0, settle_strain: 0.2, settle_time: 0, undrained_settle_time: 0, checkpoint_every: 0.05, sample_every: 0.01}
output: {snapshot_every: 0.5}
YAML
t0=$(date +%s.%N)
"$dst" run "$work/run.yaml" -o "$work/straight" -q >/dev/null
# The kill moments scale with this build's speed (a sanitizer build is ~5x slower):
# fixed moments would land after the end in a fast build and test nothing.
straight_seconds=$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$(date +%s.%N)")

fields='phi phi_err eta eta_err mu mu_err chi_f chi_f_err z pressure steps strain transient_strain'
extract() { python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(' '.join(repr(s[k]) for k in sys.argv[2:]))" "$@"; }

# SIGTERM: clean stop with a checkpoint and exit code 3
set +e
"$dst" run "$work/run.yaml" -o "$work/term" -q >/dev/null 2>&1 &
pid=$!
# once shearing has started (the first checkpoint exists), stop it
for _ in $(seq 300); do [ -f "$work/term/checkpoint.h5" ] && break; sleep 0.05; done
sleep "$(python3 -c 'import sys; print(round(0.05 * float(sys.argv[1]), 3))' "$straight_seconds")"
kill -TERM $pid
wait $pid
rc=$?
set -e
if [ -f "$work/term/run.h5" ]; then
  echo "note: run finished before SIGTERM arrived"
else
  [ $rc -eq 3 ] || { echo "FAIL: SIGTERM exit code $rc, expected 3"; exit 1; }
  [ -f "$work/term/checkpoint.h5" ] || { echo "FAIL: no checkpoint after SIGTERM"; exit 1; }
fi

# A resumed run that exited 0: its files are all there, its checkpoint is gone, and
# its summary is the straight run's to the bit.
check_finished() {
  for f in run.h5 end_state.h5 summary.json; do
    [ -f "$work/killed/$f" ] || { echo "FAIL: the resumed run exited 0 without $f"; exit 1; }
  done
  [ ! -f "$work/killed/checkpoint.h5" ] || { echo "FAIL: a finished run kept its checkpoint.h5"; exit 1; }
  local a b
  a=$(extract "$work/straight/summary.json" $fields)
  b=$(extract "$work/killed/summary.json" $fields)
  if [ "$a" != "$b" ]; then
    echo "FAIL: resumed summary differs from the straight run"
    echo " straight: $a"
    echo " resumed:  $b"
    exit 1
  fi
}

kills=0
attempts=0
# Done is what a user sees as done: `dst run` exits 0 (summary.json written). A
# SIGKILL may land after run.h5 is published but before the end state and
# summary.json; running again must then finish the hand-over without recomputing.
while :; do
  attempts=$((attempts + 1))
  [ $attempts -lt 200 ] || { echo "FAIL: no completion after $attempts attempts ($kills SIGKILLs)"; exit 1; }
  "$dst" run "$work/run.yaml" -o "$work/killed" -q >/dev/null 2>&1 &
  pid=$!
  # random moments between 10 % and 50 % of a straight run's time; once 10 kills
  # landed, let it finish
  if [ $kills -lt 10 ]; then
    sleep "$(python3 -c 'import random,sys; print(round(random.uniform(0.1, 0.5) * float(sys.argv[1]), 3))' "$straight_seconds")"
    if kill -KILL $pid 2>/dev/null; then kills=$((kills + 1)); fi
  fi
  rc=0
  wait $pid 2>/dev/null || rc=$?
  if [ $rc -eq 0 ]; then
    [ $kills -lt 10 ] || break
    # it finished before the tenth kill: check this one, then start over
    check_finished
    rm -rf "$work/killed"
  fi
done
check_finished
echo "ok: $kills SIGKILLs in $attempts attempts (a straight run takes ${straight_seconds} s), resumed summary identical to the straight run"
