#!/usr/bin/env bash
# Soak: a small family made by `dst make -j 2 -k` under repeated random SIGKILL
# (of dst make alone, of one engine, of make and engines at once: >= 30 kills),
# a full disk (ulimit -f) at a random moment, one bit-flipped checkpoint and one
# truncated run.h5 of a finished run. It must end with every run done, every
# summary bitwise equal to an undisturbed make of the same family in another
# folder, no claim.lock left, and no run counted done that measured nothing.
#   soak.sh DST [SEED]
# SEED (default: random) fixes the kill moments and victims; it is printed, so a
# failure can be replayed.
set -euo pipefail
dst=$1
seed=${2:-$(od -An -N2 -tu2 /dev/urandom | tr -d ' ')}
RANDOM=$seed
echo "soak: seed $seed"
work=$(mktemp -d)
groups=""   # process groups started here, killed on exit whatever happens
cleanup() {
  for g in $groups; do kill -KILL -- "-$g" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  [ -f "$work/soak.out" ] && { echo "--- the last lines of the soak's makes:"; tail -n 25 "$work/soak.out"; }
  exit 1
}
py=/usr/bin/python3
[ -x "$py" ] || py=python3

cat > "$work/soak.yaml" <<'YAML'
family: soak
protocol: const_fcl_pd
base:
  system: {n: 80, lx: 8}
  run: {strain: 24, transient: 0.5, settle_strain: 0.1, settle_time: 0, undrained_settle_time: 0,
        checkpoint_every: 0.05, sample_every: 0.05}
  output: {snapshot_every: 4}
values:
  fcl: 0.1
  J: [2.0e-3, 3.0e-3, 5.0e-3, 1.0e-2]
YAML
runs=4

"$dst" make "$work/soak.yaml" --results "$work/ref" -j 2 >"$work/ref.out" 2>&1 \
  || { cat "$work/ref.out"; fail "the undisturbed make failed"; }

# Seconds as a decimal, uniformly in [lo, hi) hundredths.
random_seconds() { local c=$(($1 + RANDOM % ($2 - $1))); printf '%d.%02d' $((c / 100)) $((c % 100)); }
# Live processes of process group $1 (their pids), from /proc: no procps needed.
members() {
  local stat line rest state ppid pgrp
  for stat in /proc/[0-9]*/stat; do
    { read -r line <"$stat"; } 2>/dev/null || continue  # a builtin: no process per entry
    rest=${line##*) }
    read -r state ppid pgrp _ <<<"$rest"
    [ "$pgrp" = "$1" ] && [ "$state" != Z ] && echo "${stat//[^0-9]/}"
  done
  return 0
}
# Kills process group $1 and waits until none of it is left.
kill_group() {
  local left
  left=$(members "$1" | wc -l)
  [ "$left" -eq 0 ] || kills=$((kills + 1))
  kill -KILL -- "-$1" 2>/dev/null || true
  for _ in $(seq 200); do [ -z "$(members "$1")" ] && return 0; sleep 0.05; done
  fail "process group $1 survived SIGKILL"
}
done_runs() { ls "$work/soak/runs"/*/record.json 2>/dev/null | wc -l; }

# Starts `dst make` in its own process group (its engines join it), leader pid in $make.
start_make() {
  setsid "$dst" make "$work/soak.yaml" --results "$work/soak" -j 2 -k >>"$work/soak.out" 2>&1 &
  make=$!
  groups="$groups $make"
}

kills=0
disk_full_at=$((3 + RANDOM % 8))
disk_full_done=""
flipped=""
truncated=""
iteration=0
while :; do
  iteration=$((iteration + 1))
  [ $iteration -le 300 ] || fail "no end after $iteration makes ($kills kills)"
  if [ $kills -ge 30 ] && [ -n "$disk_full_done" ] && [ -n "$flipped" ] && [ -n "$truncated" ]; then break; fi
  # Every run done (none damaged) before the disturbances are through: nothing is left to kill.
  if [ "$(done_runs)" -eq $runs ] && [ -n "$truncated" ] && "$dst" make "$work/soak.yaml" --results "$work/soak" -n 2>&1 \
      | grep -q " 0 to run"; then
    fail "the family finished after $kills kills (want 30): lengthen run.strain"
  fi

  if [ $iteration -eq "$disk_full_at" ]; then
    # A full disk at a random moment: writes beyond a random size fail (EFBIG).
    limit=$((20 + RANDOM % 200))
    echo "iteration $iteration: disk full beyond $limit KiB" >>"$work/soak.out"
    ( trap '' XFSZ; ulimit -f $limit; exec setsid "$dst" make "$work/soak.yaml" --results "$work/soak" -j 2 -k ) \
      >>"$work/soak.out" 2>&1 &
    make=$!
    groups="$groups $make"
    sleep "$(random_seconds 100 300)"
    kill_group "$make"
    wait "$make" 2>/dev/null || true
    disk_full_done=yes
    continue
  fi

  echo "iteration $iteration: $kills kills so far, $(done_runs) runs done" >>"$work/soak.out"
  start_make
  sleep "$(random_seconds 5 50)"
  case $((RANDOM % 3)) in
    0) # dst make alone: its engines run on, orphaned, until their group is killed
      kill -KILL "$make" 2>/dev/null && kills=$((kills + 1))
      sleep "$(random_seconds 2 30)" ;;
    1) # one engine: make sees it killed by signal 9 and, with -k, goes on
      engine=$(members "$make" | grep -vx "$make" | head -n 1 || true)
      if [ -n "$engine" ] && kill -KILL "$engine" 2>/dev/null; then kills=$((kills + 1)); fi
      sleep "$(random_seconds 2 30)" ;;
    *) ;; # make and engines at once (below)
  esac
  kill_group "$make"
  wait "$make" 2>/dev/null || true

  # Nothing of ours runs now: damage one file of each kind, once.
  if [ -z "$flipped" ]; then
    checkpoint=$(ls "$work/soak/runs"/*/checkpoint.h5 2>/dev/null | head -n 1 || true)
    if [ -n "$checkpoint" ]; then
      # 64 bytes of the stored positions flipped (a contiguous dataset: h5py gives its offset)
      "$py" - "$checkpoint" <<'PY'
import sys, h5py
path = sys.argv[1]
with h5py.File(path, "r") as f:
    offset = f["checkpoint/x"].id.get_offset()
assert offset is not None, "checkpoint/x is not contiguous"
with open(path, "r+b") as f:
    f.seek(offset)
    data = bytearray(f.read(64))
    f.seek(offset)
    f.write(bytes(b ^ 0x5A for b in data))
PY
      flipped=$checkpoint
      echo "iteration $iteration: flipped 64 bytes of $checkpoint" >>"$work/soak.out"
    fi
  fi
  if [ -z "$truncated" ]; then
    for record in "$work/soak/runs"/*/record.json; do
      [ -f "$record" ] || continue
      run_h5=$(dirname "$record")/run.h5
      [ -f "$run_h5" ] || continue
      size=$(wc -c <"$run_h5")
      truncate -s $((size / 2)) "$run_h5"
      truncated=$run_h5
      echo "iteration $iteration: truncated $run_h5 to $((size / 2)) bytes" >>"$work/soak.out"
      break
    done
  fi
done

# Undisturbed now: the make must finish every run.
"$dst" make "$work/soak.yaml" --results "$work/soak" -j 2 >>"$work/soak.out" 2>&1 \
  || { tail -n 40 "$work/soak.out"; fail "the final make failed"; }
[ "$(done_runs)" -eq $runs ] || fail "$(done_runs) of $runs runs done"
status=$("$dst" status "$work/soak.yaml" --results "$work/soak" 2>&1) || fail "dst status: $status"
leftover=$(find "$work/soak" -name claim.lock)
[ -z "$leftover" ] || fail "claims left: $leftover"
ls "$(dirname "$flipped")"/checkpoint.h5.corrupt-* >/dev/null 2>&1 \
  || fail "the flipped checkpoint $flipped was not set aside"
grep -q "set aside" "$(dirname "$flipped")/log.txt" || fail "the set-aside is not in the run's log"

# Every summary (timings aside) bitwise equal to the undisturbed make's, and
# every record a measurement.
"$py" - "$work/ref" "$work/soak" $runs <<'PY' || fail "summaries differ from the undisturbed make"
import json, math, pathlib, sys
ref, soak, runs = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), int(sys.argv[3])
untimed = lambda s: {k: v for k, v in s.items() if not k.endswith("_seconds") and k not in ("git_describe", "command_line")}
records = sorted((ref / "runs").glob("*/record.json"))
assert len(records) == runs, f"{len(records)} reference records"
bad = 0
for r in records:
    a = json.loads(r.read_text())["summary"]
    b = json.loads((soak / "runs" / r.parent.name / "record.json").read_text())["summary"]
    if untimed(a) != untimed(b) or json.dumps(untimed(a)) != json.dumps(untimed(b)):
        bad += 1
        print(f"{r.parent.name}: " + ", ".join(f"{k} {a.get(k)!r} vs {b.get(k)!r}" for k in untimed(a) if a.get(k) != b.get(k)))
    ok = b["termination"] in ("completed", "target_error_reached") and b["samples"] >= 4 \
        and isinstance(b["phi"], float) and b["phi"] > 0 and not math.isnan(b["eta"])
    if not ok:
        bad += 1
        print(f"{r.parent.name}: counted done but measured nothing: {b}")
sys.exit(1 if bad else 0)
PY
echo "ok: $kills SIGKILLs over $iteration makes, a full disk, $flipped set aside, $truncated redone;" \
  "$runs runs complete and bitwise equal to the undisturbed make, no claim left"
