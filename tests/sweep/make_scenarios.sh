#!/usr/bin/env bash
# End-to-end scenarios of `dst make` / `dst status` with the fake runner.
# Usage: make_scenarios.sh DST_BINARY SOURCE_DIR SCENARIO
set -uo pipefail
DST=$1 SRC=$2 SCENARIO=$3
export DST_RUNNER=$SRC/tests/fake_runner/fake_dst_run.py
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
export FAKE_RUNNER_LOG=$WORK/calls.log
: > calls.log

fail() { echo "FAIL [$SCENARIO]: $*"; exit 1; }
calls() { wc -l < calls.log | tr -d ' '; }
expect_calls() { [ "$(calls)" -eq "$1" ] || fail "expected $1 runner calls, got $(calls): $(cat calls.log)"; : > calls.log; }
# A substring test, not grep -F: grep would take each line of a multi-line
# expectation as a pattern of its own and pass when any one of them matched.
expect_in() { [[ "$2" == *"$1"* ]] || fail "expected '$1' in output:
$2"; }

# A family table's state as its table.json says it: the partial reason, or "complete".
table_state() {
  python3 -c 'import json, sys; m = json.load(open(sys.argv[1])); print(m["partial_reason"] if m["partial"] else "complete")' "$1/table.json"
}

write_family() {  # name J-list [seed-list]
  cat > "$1.yaml" <<YAML
family: $1
protocol: const_fcl_pd
base:
  system: {n: 200, lx: 16}
  run: {strain: 3}
values:
  fcl: 0.1
  J: $2
${3:+  system.seed: $3}
YAML
}

write_chain() {  # name J-list: a family warm-started along J (largest J first)
  write_family "$1" "$2"
  sed -i '/^protocol:/a warm_start: along J' "$1.yaml"
}
stop_make_midway() {  # SIGNAL LOG-LINE: a make of two slow runs stopped by SIGNAL
  # once both have started: runs stopped with their checkpoints, claims released,
  # nothing done, LOG-LINE in its output; the next make redoes exactly those two.
  write_family fam "[0.01, 0.02]"
  FAKE_RUNNER_SLEEP=5 "$DST" make fam.yaml --results res -j 2 > a.log 2>&1 &
  local pid=$!
  # Stop once both runs have started (a fixed sleep raced a loaded machine).
  for _ in $(seq 100); do [ "$(calls)" -ge 2 ] && break; sleep 0.05; done
  sleep 0.3
  kill -"$1" $pid
  wait $pid && fail "a make stopped by SIG$1 must exit non-zero"
  grep -qF -- "$2" a.log || fail "no '$2' in the stopped make's output: $(cat a.log)"
  ls res/runs/*/record.json >/dev/null 2>&1 && fail "records written by stopped runs"
  ls res/runs/*/claim.lock >/dev/null 2>&1 && fail "claims left behind"
  expect_calls 2
  "$DST" make fam.yaml --results res >/dev/null || fail "resume failed"
  expect_calls 2
  [ "$(ls res/runs/*/record.json | wc -l)" -eq 2 ] || fail "records missing after resume"
}
id_of() {  # results-dir J: the id of the run whose run.yaml has that J
  grep -l "J: $2\$" "$1"/runs/*/run.yaml | head -1 | xargs dirname | xargs basename
}

case $SCENARIO in
quick_workflow)
  # Every protocol end to end; the second invocation does nothing.
  out=$("$DST" make "$SRC/workflows/quick.yaml" -j 2 --results res const_phi binary clm_pd clm_gd d_family references 2>&1) || fail "first make failed: $out"
  expect_calls 44
  for t in quick_const_phi quick_binary quick_clm_pd quick_clm_gd quick_d_family quick_references; do
    [ -s res/$t/table.csv ] || fail "no table for $t"
    [ "$(wc -l < res/$t/table.csv)" -ge 5 ] || fail "table $t too short"
    ! grep -q '^#' res/$t/table.csv || fail "table $t has a '#' line: plain CSV has none"
    [ "$(table_state res/$t)" = complete ] || fail "table $t: table.json says $(table_state res/$t)"
  done
  head -1 res/quick_binary/table.csv | grep -q '^run_id,family,protocol,model,J,fcl,fcl_gd,frictional_fraction,phi_target,rate' || fail "table header"
  # Standard readers take the first line for the header (issue 22), and table.json names every column in order.
  python3 - res/quick_binary/table.csv <<'PY' || fail "table.csv is not plain CSV or table.json does not describe it"
import csv, json, os, sys
path = sys.argv[1]
names = next(csv.reader(open(path)))
rows = list(csv.DictReader(open(path)))
assert list(rows[0]) == names and names[0] == "run_id" and len(rows) >= 5, names
meta = json.load(open(os.path.join(os.path.dirname(path), "table.json")))
assert meta["schema"] == "dst.table" and meta["table"] == "table.csv", meta
assert [c["name"] for c in meta["columns"]] == names, meta["columns"]
assert all(c["description"] for c in meta["columns"]), meta["columns"]
assert {c["name"]: c["unit"] for c in meta["columns"]}["eta"] == "eta0"
PY
  out=$("$DST" make "$SRC/workflows/quick.yaml" -j 2 --results res const_phi binary clm_pd clm_gd d_family references 2>&1) || fail "second make failed: $out"
  expect_calls 0
  expect_in "all 44 run(s) up to date" "$out"
  out=$("$DST" status "$SRC/workflows/quick.yaml" --results res 2>&1)
  expect_in "quick_binary                25    25" "$out"
  ;;
change_one_value)
  write_family fam "[0.01, 0.02, 0.03]"
  "$DST" make fam.yaml --results res -j 2 >/dev/null || fail "first make"
  expect_calls 3
  write_family fam "[0.01, 0.02, 0.05]"
  out=$("$DST" make fam.yaml --results res -n --explain)
  # J = 0.01 and 0.02 are unchanged, 0.05 replaces 0.03: two up to date, one to run.
  expect_in "2 up to date" "$out"
  expect_in "would run" "$out"
  [ "$(grep -c 'would run' <<<"$out")" -eq 1 ] || fail "dry run should list one run: $out"
  expect_in "J=0.05): never run" "$out"
  expect_calls 0
  [ ! -e res/runs/*/claim.lock ] || fail "dry run left a claim"
  "$DST" make fam.yaml --results res >/dev/null || fail "second make"
  expect_calls 1
  grep -q ',0.05,' res/fam/table.csv || fail "table not updated"
  ;;
killed_run)
  write_family fam "[0.01, 0.02]"
  out=$(FAKE_RUNNER_CRASH_IF="J: 0.02" "$DST" make fam.yaml --results res -k 2>&1) && fail "make should fail"
  expect_in "killed by signal 9" "$out"
  expect_calls 2
  id=$(grep -l 'J: 0.02' res/runs/*/run.yaml | xargs dirname | xargs basename)
  [ ! -e res/runs/$id/record.json ] || fail "killed run has a record"
  [ -e res/runs/$id/checkpoint.h5 ] || fail "checkpoint removed"
  out=$("$DST" status fam.yaml --results res --explain)
  expect_in "failed" "$out"
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "$id" "$out"
  # --no-runs: a table of the run that is done, marked partial in table.json (the CSV stays plain).
  out=$("$DST" make fam.yaml --results res --no-runs 2>&1) || fail "--no-runs failed: $out"
  expect_calls 0
  [ "$(table_state res/fam)" = "1 of 2 runs done (dst make --no-runs)" ] || fail "partial table: $(cat res/fam/table.json)"
  head -1 res/fam/table.csv | grep -q '^run_id,' || fail "the partial table's first line is not its header"
  [ "$(wc -l < res/fam/table.csv)" -eq 2 ] || fail "the partial table should be the header and the done run"
  ! grep -q "^$id," res/fam/table.csv || fail "the partial table lists the killed run"
  "$DST" make fam.yaml --results res >/dev/null || fail "rerun failed"
  expect_calls 1
  [ -e res/runs/$id/record.json ] || fail "redone run has no record"
  [ "$(table_state res/fam)" = complete ] || fail "the complete table is still partial: $(cat res/fam/table.json)"
  [ "$(wc -l < res/fam/table.csv)" -eq 3 ] || fail "the complete table should have both runs"
  ;;
blow_up)
  write_family fam "[0.01, 0.02, 0.03]"
  out=$(FAKE_RUNNER_FAIL_IF="J: 0.02" "$DST" make fam.yaml --results res -j 1 -k 2>&1) && fail "make should fail"
  expect_in "FAILED" "$out"
  expect_in "blow_up: fake blow-up" "$out"
  expect_in "log: res/runs/" "$out"
  expect_calls 3   # -k: the others still ran
  [ ! -e res/fam/table.csv ] || fail "an incomplete family wrote a table"
  [ "$(ls res/runs/*/record.json | wc -l)" -eq 2 ] || fail "expected 2 records"
  ;;
concurrent)
  write_family fam "[0.01, 0.02, 0.03, 0.04]"
  FAKE_RUNNER_SLEEP=1 "$DST" make fam.yaml --results res -j 2 > a.log 2>&1 &
  a=$!
  FAKE_RUNNER_SLEEP=1 "$DST" make fam.yaml --results res -j 2 > b.log 2>&1 &
  b=$!
  wait $a || fail "first make: $(cat a.log)"
  wait $b || fail "second make: $(cat b.log)"
  expect_calls 4
  [ "$(ls res/runs/*/record.json | wc -l)" -eq 4 ] || fail "records missing"
  ;;
stale_claim)
  write_family fam "[0.01]"
  "$DST" make fam.yaml --results res -n >/dev/null
  id=$("$DST" make fam.yaml --results res -n | awk '/would run/{print $3}')
  mkdir -p res/runs/$id
  echo "999999 $(hostname)" > res/runs/$id/claim.lock   # a dead pid on this host
  "$DST" make fam.yaml --results res >/dev/null || fail "stale claim not taken over"
  expect_calls 1
  ;;
empty_claim)
  # An empty claim (a full disk during the claim write, a crash between open and
  # write) older than a few seconds is stale: taken over with a warning, never
  # waited on forever. So is a claim naming a pid that now belongs to another
  # process (a container restart: the start time differs), and one from before a reboot.
  write_family fam "[0.01, 0.02, 0.03]"
  ids=$("$DST" make fam.yaml --results res -n | awk '/would run/{print $3}')
  set -- $ids
  mkdir -p res/runs/$1 res/runs/$2 res/runs/$3
  : > res/runs/$1/claim.lock
  touch -d '1 minute ago' res/runs/$1/claim.lock
  echo "$$ $(hostname) $(cat /proc/sys/kernel/random/boot_id) 1" > res/runs/$2/claim.lock   # a live pid, another start
  echo "$$ $(hostname) 00000000-0000-0000-0000-000000000000 1" > res/runs/$3/claim.lock    # another boot
  out=$(timeout 120 "$DST" status fam.yaml --results res --explain 2>&1)
  expect_in "stale: empty or unreadable" "$out"
  expect_in "now belongs to another process" "$out"
  expect_in "this host rebooted since the claim" "$out"
  out=$(timeout 120 "$DST" make fam.yaml --results res 2>&1); code=$?
  [ $code -eq 0 ] || fail "make over stale claims: exit $code: $out"
  expect_in "warning: taking over the stale claim" "$out"
  expect_calls 3
  ls res/runs/*/claim.lock* >/dev/null 2>&1 && fail "claims left behind"
  ;;
live_claim_status)
  # dst status names the holder of a live claim and why it is believed alive.
  write_family fam "[0.01]"
  id=$("$DST" make fam.yaml --results res -n | awk '/would run/{print $3}')
  mkdir -p res/runs/$id
  start=$(awk '{sub(/.*\) /, ""); print $20}' /proc/$$/stat)
  echo "$$ $(hostname) $(cat /proc/sys/kernel/random/boot_id) $start" > res/runs/$id/claim.lock
  out=$("$DST" status fam.yaml --results res --explain 2>&1)
  expect_in "running" "$out"
  expect_in "claimed by pid $$ on $(hostname) (believed alive: dst make pid $$ runs, started at tick $start as the claim records)" "$out"
  # --explain says how far it has come: its engine's last line of this attempt.
  printf '# dst make 2026-01-01T00:00:00Z: dst run run.yaml (never run)\nshear: strain 0.500/1.000  phi 0.8000  eta 10  elapsed 1.0min  ETA 1.0min\n' > res/runs/$id/log.txt
  out=$("$DST" status fam.yaml --results res --explain 2>&1)
  expect_in "as the claim records); last log line: shear: strain 0.500/1.000  phi 0.8000  eta 10  elapsed 1.0min  ETA 1.0min" "$out"
  # A new attempt's header alone: nothing of the earlier attempt is shown as its progress.
  printf '# dst make 2026-01-01T00:01:00Z: dst run run.yaml (an earlier attempt stopped)\n' >> res/runs/$id/log.txt
  out=$("$DST" status fam.yaml --results res --explain 2>&1)
  [[ "$out" == *"last log line"* ]] && fail "an attempt that wrote nothing yet shows a progress line: $out"
  echo "1 some-other-node" > res/runs/$id/claim.lock
  out=$("$DST" status fam.yaml --results res --explain 2>&1)
  expect_in "held on another host, some-other-node" "$out"
  # A stopped attempt (no claim): where the next make goes on from.
  rm res/runs/$id/claim.lock
  echo "shear: strain 0.250/1.000  phi 0.8000  eta 10  elapsed 0.5min  ETA 1.5min" >> res/runs/$id/log.txt
  out=$("$DST" status fam.yaml --results res --explain 2>&1)
  expect_in "partial  fcl=0.1 J=0.01 — an earlier attempt stopped before its record was written; last log line: shear: strain 0.250/1.000" "$out"
  ;;
hangup)
  # SIGHUP (a closed terminal) stops the sweep like SIGTERM.
  stop_make_midway HUP "stopping: sending SIGTERM"
  ;;
bad_input)
  cat > bad.yaml <<'YAML'
family: bad
protocol: const_fcl_pd
values:
  fcl: 0.1
  J: {from: 0.1, to: 0.01, points: 3}
YAML
  out=$("$DST" make bad.yaml --results res 2>&1); code=$?
  [ $code -eq 2 ] || fail "exit $code, expected 2"
  expect_in "bad.yaml:5:13: values.J.from: 0.1 must not exceed to (0.01)" "$out"
  [ ! -e res ] || fail "bad input touched results/"
  write_family fam "[0.01]"
  for j in 0 -1; do
    out=$("$DST" make fam.yaml --results res -j $j 2>&1); code=$?
    [ $code -eq 2 ] || fail "-j $j: exit $code, expected 2: $out"
    expect_in "--jobs: Value $j not in range" "$out"
  done
  [ ! -e res ] || fail "a bad -j touched results/"
  # A --results folder so deep that a run's files would pass PATH_MAX (4096):
  # refused before anything runs, with the path cut short in the message.
  deep=$WORK; for i in $(seq 17); do deep=$deep/$(printf 'r%.0s' $(seq 240)); done
  out=$("$DST" make fam.yaml --results "$deep" 2>&1); code=$?
  [ $code -eq 2 ] || fail "deep --results: exit $code, expected 2: $out"
  expect_in "--results: a run's longest file (runs/<id>/checkpoint.h5.corrupt-<time>) makes the results path" "$out"
  expect_in "(PATH_MAX): shorten it" "$out"
  [ "${#out}" -lt 600 ] || fail "the message repeats the whole path: $out"
  expect_calls 0
  ;;
figure_target)
  write_family fam "[0.01, 0.02]"
  cat > fig.py <<'PY'
import argparse, os
p = argparse.ArgumentParser()
p.add_argument("--results"); p.add_argument("--output"); p.add_argument("--input", action="append")
a = p.parse_args()
os.makedirs(a.output, exist_ok=True)
open(os.path.join(a.output, "plot.txt"), "w").write(str(a.input))
open(os.path.join(os.path.dirname(a.output), "figure_calls"), "a").write("x\n")
PY
  cat > wf.yaml <<'YAML'
workflow: wf
targets:
  fam: {family: fam.yaml}
  plot: {figure: fig.py, inputs: [fam], output: figs/plot}
  missing: {figure: nothere.py, inputs: [fam], default: false}
YAML
  "$DST" make wf.yaml --results res >/dev/null || fail "make wf"
  [ -e res/figs/plot/plot.txt ] || fail "figure not built"
  out=$("$DST" make wf.yaml --results res --explain)
  expect_in "target plot is up to date" "$out"
  [ "$(wc -l < res/figs/figure_calls)" -eq 1 ] || fail "figure rebuilt without a change"
  # A copy at another path (a clone, a worktree) finds the stamps current: they
  # record the script and its modules relative to the workflow's folder.
  mkdir moved && cp -a fam.yaml fig.py wf.yaml res moved/
  out=$(cd moved && "$DST" make wf.yaml --results res -n --explain)
  expect_in "target plot is up to date" "$out"
  write_family fam "[0.01, 0.03]"
  out=$("$DST" make wf.yaml --results res -n --explain)
  expect_in "would build target plot: its input fam will change" "$out"
  "$DST" make wf.yaml --results res >/dev/null || fail "make wf 2"
  [ "$(wc -l < res/figs/figure_calls)" -eq 2 ] || fail "figure not rebuilt after its table changed"
  out=$("$DST" make wf.yaml missing --results res 2>&1) && fail "missing script should fail"
  expect_in "does not exist" "$out"
  ;;
killed_make)
  # dst make killed with -9 leaves its engine running: a new make must wait for
  # that orphan (its pid is in the claim), then redo the run, never overlap it.
  write_family fam "[0.01]"
  FAKE_RUNNER_SLEEP=3 "$DST" make fam.yaml --results res > a.log 2>&1 &
  pid=$!
  sleep 1
  kill -9 $pid
  wait $pid 2>/dev/null
  grep -q worker res/runs/*/claim.lock || fail "the claim does not name the engine's pid"
  out=$("$DST" make fam.yaml --results res 2>&1) || fail "second make: $out"
  expect_in "is running it" "$out"
  expect_calls 2
  [ "$(ls res/runs/*/record.json | wc -l)" -eq 1 ] || fail "no record"
  ;;
real_engine)
  # The real `dst run` (no fake): a volume-controlled family, a grid and a
  # warm-started chain end to end, then nothing to do.
  unset DST_RUNNER
  out=$("$DST" make "$SRC/workflows/quick.yaml" -j 2 --results res const_phi references clm_pd 2>&1) || fail "make failed: $out"
  expect_in "runs: 12 done, 0 failed" "$out"
  grep -q 'from: "/' res/runs/*/run.yaml || fail "no warm-started run"
  for t in quick_const_phi quick_references quick_clm_pd; do
    [ "$(grep -vc '^#' res/$t/table.csv)" -eq 5 ] || fail "table $t"
    grep -q ',completed$' res/$t/table.csv || fail "table $t has no completed rows"
  done
  # Each record keeps what its errors' blocking curves need, as `dst show --blocking`
  # and the summary have them.
  for d in res/runs/*/; do
    /usr/bin/python3 - "$DST" "$d" <<'PY' || fail "blocking of ${d}record.json"
import json, subprocess, sys
dst, d = sys.argv[1], sys.argv[2]
rec = json.load(open(d + "record.json"))
shown = json.loads(subprocess.run([dst, "show", d + "run.h5", "--blocking", "--json"], check=True,
                                  capture_output=True, text=True).stdout)
for name in ("phi", "eta", "mu", "chi_f"):
    b, s = rec["blocking"][name], shown["estimates"][name]
    assert b["converged"] == s["converged"] == rec["summary"][name + "_err_converged"], (name, b, s["verdict"])
    assert b["plateau_found"] == s["plateau_found"], (name, b)
    assert b["plateau_block_size"] == s["levels"][s["plateau"]]["block_size"], (name, b)
    assert b["samples_needed"] == shown["min_plateau_blocks"] << (s["plateau"] + 1), (name, b)
PY
  done
  out=$("$DST" make "$SRC/workflows/quick.yaml" -j 2 --results res const_phi references clm_pd 2>&1) || fail "second make: $out"
  expect_in "all 12 run(s) up to date" "$out"
  ;;
longer_runs)
  # Raising a family's run.strain (or run.max_time) makes new runs that go on from
  # the finished shorter ones (the real engine): the log says so, the record names
  # its source, and the result equals a straight run's to the last bit.
  unset DST_RUNNER
  grow() {  # strain
    cat > grow.yaml <<YAML
family: grow
protocol: const_fcl_pd
base:
  system: {n: 120, lx: 12, seed: 7}
  run: {strain: $1, checkpoint_every: 0.25, settle_strain: 0.2, settle_time: 200, undrained_settle_time: 0,
        transient: 0.2, sample_every: 0.02}
values:
  fcl: 0.1
  J: [0.02]
YAML
  }
  grow 1
  "$DST" make grow.yaml --results res > a.log 2>&1 || fail "first make: $(cat a.log)"
  short=$(ls res/runs)
  grow 2
  out=$("$DST" make grow.yaml --results res -n --explain 2>&1) || fail "dry run: $out"
  expect_in "goes on from $short" "$out"
  "$DST" make grow.yaml --results res > b.log 2>&1 || fail "second make: $(cat b.log)"
  long=$(ls res/runs | grep -v "^$short\$")
  [ -n "$long" ] || fail "raising run.strain made no new run"
  grep -qF "going on from $short" res/runs/$long/log.txt || fail "the longer run did not go on: $(cat res/runs/$long/log.txt)"
  grep -qF "continuing " res/runs/$long/log.txt || fail "the engine did not continue: $(cat res/runs/$long/log.txt)"
  "$DST" make grow.yaml --results straight > c.log 2>&1 || fail "straight make: $(cat c.log)"
  python3 - res/runs/$long/record.json straight/runs/$long/record.json "$short" <<'PY' || fail "continued and straight runs differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["summary"].get("continued_from") == sys.argv[3], a["summary"].get("continued_from")
assert "continued_from" not in b["summary"]
for key in ("phi", "phi_err", "eta", "eta_err", "mu", "chi_f", "z", "strain", "steps", "transient_strain"):
    assert a["summary"][key] == b["summary"][key], (key, a["summary"][key], b["summary"][key])
PY
  # A longer run whose source is not a continuation candidate (other fcl) starts fresh.
  sed -i 's/fcl: 0.1/fcl: 0.3/' grow.yaml
  "$DST" make grow.yaml --results res > d.log 2>&1 || fail "third make: $(cat d.log)"
  grep -L "going on from" res/runs/*/log.txt | grep -q . || fail "every run went on from another"
  # By hand, a folder that may not be continued is bad input naming the key (exit 2).
  other=$(grep -l "fcl: 0.3" res/runs/*/run.yaml | head -1)
  "$DST" run "$other" -o byhand --continue-from "res/runs/$short" > e.log 2>&1
  [ $? -eq 2 ] || fail "an incompatible --continue-from must exit 2: $(cat e.log)"
  grep -qF "a friction.* key differs" e.log || fail "no key named: $(cat e.log)"
  [ -e byhand/run.h5 ] && fail "a refused continuation wrote a run"
  # A source of another physics version is other physics, whatever its config.
  cp -r "res/runs/$short" older
  sed -i 's/"physics_version": [0-9]*/"physics_version": 3/' older/record.json
  "$DST" run "res/runs/$long/run.yaml" -o byhand --continue-from older > f.log 2>&1
  [ $? -eq 2 ] || fail "a source of another physics version must exit 2: $(cat f.log)"
  grep -qF "physics version 3" f.log || fail "no physics version named: $(cat f.log)"
  ;;
interrupted)
  # Ctrl-C stops the runs (they keep their checkpoints) the same way.
  stop_make_midway INT "interrupted"
  ;;
replicas)
  # Runs differing only in system.seed are one row: mean, and the larger of the
  # time-average error and the replicas' spread (fake phi: +0.002 per seed).
  write_family rep "[0.01, 0.04]" "[1, 2, 3]"
  "$DST" make rep.yaml --results res -j 2 >/dev/null 2>&1 || fail "make failed"
  expect_calls 6
  python3 - res/rep/table.csv <<'PY' || fail "replica rows wrong: $(cat res/rep/table.csv)"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2, rows
for r, J in zip(rows, (0.01, 0.04)):
    assert r["replicas"] == "3", r
    assert abs(float(r["phi"]) - (0.8 - 0.2 * math.sqrt(J) + 0.002)) < 1e-12, r
    # spread s = 0.002 beats the time-average 0.001: 0.002 / sqrt(3)
    assert abs(float(r["phi_err"]) - 0.002 / math.sqrt(3)) < 1e-12, r
    # no spread in eta: the time-average error, 0.01/J / sqrt(3)
    assert abs(float(r["eta_err"]) - 0.01 / J / math.sqrt(3)) < 1e-9, r
PY
  ;;
points)
  # Extra points (docs/workflows.md, "Extra points"): a seed-3 point at one row of a
  # two-seed family runs that one run (the product's ids do not move), folds into
  # that row as a third replica, and is the run a three-seed product makes.
  write_family rep "[0.01, 0.04]" "[1, 2]"
  "$DST" make rep.yaml --results res >/dev/null 2>&1 || fail "make failed"
  expect_calls 4
  printf 'points:\n  - {fcl: 0.1, J: 0.01, system.seed: 3}\n' >> rep.yaml
  out=$("$DST" make rep.yaml --results res -n --explain 2>&1) || fail "dry run with a point: $out"
  expect_in "(rep fcl=0.1 J=0.01 system.seed=3)" "$out"
  [ "$(grep -c '^would run ' <<<"$out")" -eq 1 ] || fail "a point must add one run, not redo the product:
$out"
  "$DST" make rep.yaml --results res >/dev/null 2>&1 || fail "make with a point failed"
  expect_calls 1
  python3 - res/rep/table.csv <<'PY' || fail "the point is not a third replica of its row: $(cat res/rep/table.csv)"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [(r["J"], r["replicas"]) for r in rows] == [("0.01", "3"), ("0.04", "2")], rows
# fake phi: +0.002 per seed above 1, so seeds 1, 2, 3 average +0.002
assert abs(float(rows[0]["phi"]) - (0.8 - 0.2 * math.sqrt(0.01) + 0.002)) < 1e-12, rows[0]
PY
  write_family rep3 "[0.01]" "[1, 2, 3]"
  "$DST" make rep3.yaml --results res >/dev/null 2>&1 || fail "make of the three-seed product failed"
  expect_calls 0
  ;;
status_long_name)
  # dst status keeps its columns aligned when a family's name is longer than 24.
  name=a_family_name_of_thirty_chars  # 29 characters
  write_family $name "[0.01, 0.02]"
  "$DST" make $name.yaml --results res >/dev/null || fail "make"
  out=$("$DST" status $name.yaml --results res)
  expect_in "results folder: res (--results)" "$out"
  header=$(grep '^family ' <<<"$out") row=$(grep "^$name " <<<"$out")
  # "family" padded to the name's width, a space, then "runs" right-aligned in 5
  [ "${header%%runs*}" = "family$(printf '%*s' $((${#name} - 6 + 2)) '')" ] || fail "header not padded to the name: '$header'"
  [ "${#header}" -eq "${#row}" ] || fail "header and row differ in width:
$header
$row"
  expect_in "$name     2     2" "$out"
  ;;
shared_run_families)
  # A run two families share is recorded under both, even when only one is asked for.
  write_family one "[0.01, 0.02]"
  write_family two "[0.02, 0.04]"
  cat > wf.yaml <<'YAML'
workflow: wf
targets:
  one: {family: one.yaml}
  two: {family: two.yaml}
YAML
  out=$("$DST" make wf.yaml one --results res -n 2>&1) || fail "dry run failed: $out"
  expect_in "(one,two " "$out"
  "$DST" make wf.yaml one --results res >/dev/null 2>&1 || fail "make one failed"
  expect_calls 2
  python3 - res/runs <<'PY' || fail "record families wrong"
import glob, json, sys
labels = sorted(tuple(json.load(open(f))["families"]) for f in glob.glob(sys.argv[1] + "/*/record.json"))
assert labels == [("one",), ("one", "two")], labels
PY
  ;;
older_physics_table)
  # After a physics version bump every run is a new id. `--no-runs` must not replace a
  # table of the older version's runs by a table of the few done at the new one: the
  # table is kept (and says why) until the family is re-run, then rebuilt.
  write_family fam "[0.01, 0.02]"
  "$DST" make fam.yaml --results res >/dev/null 2>&1 || fail "first make"
  expect_calls 2
  cp res/fam/table.csv old_table.csv
  cp res/fam/table.json old_table.json
  python3 - res/runs <<'PY' || fail "could not age the records"
import glob, json, sys
for f in glob.glob(sys.argv[1] + "/*/record.json"):
    r = json.load(open(f))
    r["physics_version"] -= 1  # as if made by the previous version
    json.dump(r, open(f, "w"))
PY
  out=$("$DST" make fam.yaml --results res --no-runs 2>&1) || fail "--no-runs failed: $out"
  expect_in "kept res/fam/table.csv: it holds runs of physics version" "$out"
  cmp -s res/fam/table.csv old_table.csv || fail "--no-runs rewrote the older version's table"
  cmp -s res/fam/table.json old_table.json || fail "--no-runs rewrote the older version's table.json"
  expect_calls 0
  # A kept table in the layout before issue 22 (a leading '#' units line, no
  # table.json) is rewritten header-first, the same rows byte for byte.
  { echo "# J = eta0*gammadot/P; ..."; cat old_table.csv; } > res/fam/table.csv
  rm res/fam/table.json
  out=$("$DST" make fam.yaml --results res --no-runs 2>&1) || fail "--no-runs (old layout) failed: $out"
  expect_in "rewrote res/fam/table.csv header-first with its table.json (the same rows)" "$out"
  cmp -s res/fam/table.csv old_table.csv || fail "the rewritten table is not the old header and rows"
  python3 - res/fam <<'PY' || fail "the kept table's table.json is wrong"
import hashlib, json, sys
meta = json.load(open(sys.argv[1] + "/table.json"))
csv = open(sys.argv[1] + "/table.csv", "rb").read()
assert meta["table_sha256"] == hashlib.sha256(csv).hexdigest(), meta["table_sha256"]
assert meta["partial"] is False and meta["runs_done"] == 2 == meta["runs_total"], meta
assert meta["physics_version"] >= 1 and "kept until the family is re-run" in meta["notes"][-1], meta
PY
  out=$("$DST" make fam.yaml --results res --no-runs 2>&1) || fail "second --no-runs failed: $out"
  case "$out" in *rewrote*) fail "a header-first kept table was rewritten again: $out" ;; esac
  expect_calls 0
  "$DST" make fam.yaml --results res >/dev/null 2>&1 || fail "re-run make"
  expect_calls 2
  [ "$(table_state res/fam)" = complete ] || fail "the re-run family's table is partial"
  ;;
force_runs)
  # --forcerun/--forceall redo what is up to date; --max-runs is the expansion
  # limit (what --force was); --force is refused with both names.
  write_family fam "[0.01, 0.02, 0.03]"
  "$DST" make fam.yaml --results res >/dev/null || fail "first make"
  expect_calls 3
  out=$("$DST" make fam.yaml --results res --forcerun fam -n --explain) || fail "forcerun dry run: $out"
  expect_in "3 to run" "$out"
  expect_in "forced (--forcerun fam)" "$out"
  expect_calls 0
  "$DST" make fam.yaml --results res --forcerun fam >/dev/null || fail "forcerun"
  expect_calls 3
  "$DST" make fam.yaml --results res --forceall >/dev/null || fail "forceall"
  expect_calls 3
  [ ! -e res/runs/*/forced ] || fail "a forced attempt folder was left behind"
  # A forced run that fails leaves the finished record (and run.h5) in place.
  id=$(id_of res 0.02)
  cp res/runs/$id/record.json old_record.json
  out=$(FAKE_RUNNER_FAIL_IF="J: 0.02" "$DST" make fam.yaml --results res --forceall -k 2>&1) && fail "a failed forced run must fail the make"
  expect_calls 3
  cmp -s old_record.json res/runs/$id/record.json || fail "the failed forced run replaced its record"
  [ -e res/runs/$id/run.h5 ] || fail "the failed forced run removed run.h5"
  out=$("$DST" status fam.yaml --results res) || fail "status after a failed forced run: $out"
  grep -qE '^fam +3 +3 ' <<<"$out" || fail "the family is not 3 of 3 done: $out"
  "$DST" make fam.yaml --results res >/dev/null || fail "make after the failed forced run"
  expect_calls 0
  out=$("$DST" make fam.yaml --results res --forcerun nosuch 2>&1); code=$?
  [ $code -eq 2 ] || fail "unknown --forcerun target: exit $code"
  expect_in "no such target" "$out"
  out=$("$DST" make fam.yaml --results res --force 2>&1); code=$?
  [ $code -eq 2 ] || fail "--force: exit $code, expected 2"
  expect_in "--max-runs N" "$out"
  expect_in "--forceall" "$out"
  expect_calls 0
  printf 'max_runs: 2\n' >> fam.yaml
  out=$("$DST" make fam.yaml --results res -n 2>&1) && fail "over max_runs must fail"
  expect_in "raise max_runs or pass --max-runs N" "$out"
  "$DST" make fam.yaml --results res -n --max-runs 3 >/dev/null || fail "--max-runs 3"
  ;;
where)
  # --where 'KEY OP VALUE' starts only the runs it selects; the rest are treated as
  # --no-runs treats runs not done (partial table), and a later make runs them.
  write_family fam "[0.001, 0.003, 0.01, 0.03]"
  # Bad input: exit 2 naming the text, the key and the constraint; nothing created.
  out=$("$DST" make fam.yaml --results res --where 'control.j>=1e-3' 2>&1); code=$?
  [ $code -eq 2 ] || fail "unknown --where key: exit $code, expected 2: $out"
  expect_in "--where 'control.j>=1e-3': control.j: unknown key (did you mean 'control.J'?)" "$out"
  expect_in "the keys of control: control.J, control.mode" "$out"
  for bad in 'control.J=>1e-3|operator' 'friction.model<clm|orders numbers' 'control.J>=abc|not a finite number'; do
    out=$("$DST" make fam.yaml --results res --where "${bad%%|*}" 2>&1); code=$?
    [ $code -eq 2 ] || fail "--where '${bad%%|*}': exit $code, expected 2: $out"
    expect_in "--where '${bad%%|*}': " "$out"
    expect_in "${bad##*|}" "$out"
  done
  out=$("$DST" status fam.yaml --results res --where 'control.jj==1' 2>&1); code=$?
  [ $code -eq 2 ] || fail "status with an unknown --where key: exit $code"
  [ ! -e res ] || fail "a bad --where touched the results folder: $(find res)"
  expect_calls 0
  # The dry run lists only the selected runs that would run, and how many are left out;
  # a target named after --where stays a target.
  out=$("$DST" make fam.yaml --results res -n --where 'control.J >= 1e-2' fam) || fail "dry run: $out"
  [ "$(grep -c 'would run' <<<"$out")" -eq 2 ] || fail "the dry run should list two runs: $out"
  expect_in "J=0.01)" "$out"
  expect_in "J=0.03)" "$out"
  ! grep -q 'J=0.00[13])' <<<"$out" || fail "the dry run lists a run --where leaves out: $out"
  expect_in "fam: --where 'control.J >= 1e-2' selects 2 of 4 run(s); 2 run(s) to do left out (not started)" "$out"
  out=$("$DST" make fam.yaml --results res -n --explain --where 'control.J>=1e-2' --where 'system.seed==1') || fail "explain: $out"
  [ "$(grep -c '^left out .*not selected by --where' <<<"$out")" -eq 2 ] || fail "--explain should name the two left out: $out"
  expect_calls 0
  ! ls res/runs/*/run.yaml >/dev/null 2>&1 || fail "the dry run prepared runs"
  # A real make runs exactly those two and leaves a partial table.
  out=$("$DST" make fam.yaml --results res --where 'control.J>=1e-2' 2>&1) || fail "make --where: $out"
  expect_calls 2
  [ "$(ls res/runs/*/record.json | wc -l)" -eq 2 ] || fail "expected two records: $(ls res/runs/*)"
  for record in res/runs/*/record.json; do
    grep -qE '^  J: 0\.0[13]$' "$(dirname "$record")/run.yaml" || fail "a record of a run not selected: $record"
  done
  [ "$(table_state res/fam)" = "2 of 4 runs done (dst make --no-runs)" ] || fail "partial table: $(cat res/fam/table.json)"
  [ "$(wc -l < res/fam/table.csv)" -eq 3 ] || fail "the partial table should be the header and two runs"
  out=$("$DST" status fam.yaml --results res --where 'control.J>=1e-2') || fail "status --where: the selected are done: $out"
  grep -qE '^fam +2 +2 ' <<<"$out" || fail "status --where should count 2 of 2: $out"
  out=$("$DST" status fam.yaml --results res) && fail "status without --where: the family is not done"
  grep -qE '^fam +4 +2 ' <<<"$out" || fail "status should count 2 of 4: $out"
  # The selected are cached; a make without --where runs the rest and completes the table.
  out=$("$DST" make fam.yaml --results res --where 'control.J>=0.01' 2>&1) || fail "second make --where: $out"
  expect_calls 0
  expect_in "nothing selected to run" "$out"
  out=$("$DST" make fam.yaml --results res 2>&1) || fail "make without --where: $out"
  expect_calls 2
  [ "$(table_state res/fam)" = complete ] || fail "the table is still partial: $(cat res/fam/table.json)"
  [ "$(wc -l < res/fam/table.csv)" -eq 5 ] || fail "the complete table should have all four runs"
  # A selected run warm-started from a run left out waits for it.
  write_chain chain "[0.02, 0.002]"
  out=$("$DST" make chain.yaml --results res2 -n --explain --where 'control.J<=2e-3') || fail "chain dry run: $out"
  ! grep -q 'would run' <<<"$out" || fail "a run whose warm-start source is left out would run: $out"
  expect_in "is left out by --where 'control.J<=2e-3'" "$out"
  ;;
find_runs)
  # dst find lists id, state and folder of the runs matching a partial state point.
  write_family fam "[0.01, 0.02]"
  "$DST" make fam.yaml --results res >/dev/null || fail "make"
  expect_calls 2
  id=$(id_of res 0.01)
  out=$("$DST" find fam.yaml control.J=1e-2 friction.fcl=0.1 --results res) || fail "find in the workflow: $out"
  [ "$(wc -l <<<"$out")" -eq 1 ] || fail "expected one match: $out"
  expect_in "$id done    res/runs/$id fam fcl=0.1 J=0.01" "$out"
  out=$("$DST" find control.J=0.010 --results res) || fail "find over the folder: $out"
  expect_in "$id done    res/runs/$id fam" "$out"
  out=$("$DST" find fam.yaml system.n=200 --results res)
  [ "$(wc -l <<<"$out")" -eq 2 ] || fail "system.n=200 should match both: $out"
  write_family fam "[0.01, 0.02, 0.04]"
  out=$("$DST" find fam.yaml control.J=0.04 --results res) || fail "find a missing run: $out"
  expect_in "missing" "$out"
  out=$("$DST" find fam.yaml control.J=0.5 --results res 2>&1); code=$?
  [ $code -eq 1 ] || fail "no match: exit $code"
  out=$("$DST" find fam.yaml control.JJ=1 --results res 2>&1); code=$?
  [ $code -eq 2 ] || fail "unknown key: exit $code"
  expect_in "did you mean 'control.J'" "$out"
  ;;
dag)
  # --dag prints the graph as DOT (families, runs, tables, targets, warm starts);
  # -o renders it with dot, and says so clearly where dot is missing.
  write_chain fam "[0.01, 0.02]"
  cat > fig.py <<'PY'
PY
  cat > wf.yaml <<'YAML'
workflow: wf
targets:
  fam: {family: fam.yaml}
  plot: {figure: fig.py, inputs: [fam], output: figs/plot}
YAML
  out=$("$DST" make wf.yaml --dag --results res) || fail "--dag: $out"
  expect_calls 0
  [ ! -e res ] || fail "--dag touched the results folder"
  expect_in 'digraph "wf" {' "$out"
  expect_in '"family:fam" -> "run:' "$out"
  expect_in '-> "table:fam";' "$out"
  expect_in '"table:fam" -> "target:plot";' "$out"
  expect_in '[style=dashed, label="warm start"]' "$out"
  [ "$(grep -c 'shape=ellipse' <<<"$out")" -eq 2 ] || fail "expected two run nodes: $out"
  mkdir bin
  ln -s "$(command -v bash)" bin/bash
  out=$(PATH=$WORK/bin "$DST" make wf.yaml --dag -o g.svg --results res 2>&1); code=$?
  [ $code -eq 1 ] || fail "no dot: exit $code"
  expect_in "apt-get install graphviz" "$out"
  printf '#!/bin/bash\necho "$@" > %s/dot_args; cat "$2" > "${@: -1}"\n' "$WORK" > bin/dot
  chmod +x bin/dot
  out=$(PATH=$WORK/bin:$PATH "$DST" make wf.yaml --dag -o out/g.svg --results res 2>&1) || fail "render: $out"
  grep -q '^-Tsvg ' dot_args || fail "dot not asked for svg: $(cat dot_args)"
  grep -q 'digraph' out/g.svg || fail "dot did not get the graph"
  out=$("$DST" make wf.yaml -o g.svg --results res 2>&1); code=$?
  [ $code -eq 2 ] || fail "-o without --dag: exit $code"
  ;;
explain_changes)
  # --explain names the keys that changed against the record a new run replaces.
  write_family fam "[0.01, 0.02, 0.03]"
  "$DST" make fam.yaml --results res >/dev/null || fail "first make"
  write_family fam "[0.01, 0.02, 0.05]"
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "J=0.05): never run (no results/runs/<id>/); differs from the stored record $(id_of res 0.03): control.J: 0.03 → 0.05" "$out"
  sed -i 's/strain: 3/strain: 4/' fam.yaml
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "$(id_of res 0.02): run.strain: 3 → 4" "$out"
  ;;
warm_start_inputs)
  # A run whose warm-start source lost its record or run.h5, or was redone, is
  # stale: the source runs first, then the runs downstream of it.
  write_chain fam "[0.01, 0.02, 0.03]"
  "$DST" make fam.yaml --results res >/dev/null || fail "first make"
  expect_calls 3
  root=$(id_of res 0.03) mid=$(id_of res 0.02)
  rm res/runs/$root/record.json
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "its warm-start source $root is not done" "$out"
  expect_in "its warm-start source $mid runs again" "$out"
  "$DST" make fam.yaml --results res >/dev/null || fail "make after a lost record"
  expect_calls 3
  # A source that lost its run.h5 but kept its end state is the same state.
  rm res/runs/$root/run.h5
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "every run has a valid record.json" "$out"
  rm res/runs/$root/end_state.h5
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "its warm-start source $root lost its run.h5 and has no intact end_state.h5" "$out"
  "$DST" make fam.yaml --results res >/dev/null || fail "make after a lost run.h5"
  expect_calls 3
  # The source redone behind its back (another record): downstream is stale.
  python3 - res/runs/$root/record.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); r["provenance"]["finished"] = "another time"
json.dump(r, open(sys.argv[1], "w"), indent=2)
PY
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "its warm-start source $root was redone since it ran" "$out"
  "$DST" make fam.yaml --results res >/dev/null || fail "make after a redone source"
  expect_calls 2
  # A fresh clone (records, no run.h5 anywhere) is up to date.
  rm res/runs/*/run.h5 res/runs/*/end_state.h5
  out=$("$DST" make fam.yaml --results res) || fail "clone-like make: $out"
  expect_in "all 3 run(s) up to date" "$out"
  expect_calls 0
  ;;
target_error_warning)
  # A run that ends completed above run.target_rel_error says so: dst run on
  # stderr and in summary.json, dst status from the record.
  write_family fam "[0.01, 0.02]"
  sed -i 's/run: {strain: 3}/run: {strain: 3, target_rel_error: 0.01}/' fam.yaml
  grep -q 'target_rel_error: 0.01' fam.yaml || fail "write_family changed its run: line"
  "$DST" make fam.yaml --results res >/dev/null || fail "make"
  out=$("$DST" status fam.yaml --results res)
  expect_in "warning: 2 run(s) of fam missed run.target_rel_error" "$out"
  expect_in "eta relative error 0.0333" "$out"
  out=$("$DST" status fam.yaml --results res --explain)
  expect_in "; warning: run.target_rel_error 0.01 not reached" "$out"
  cat > run.yaml <<'YAML'
system: {n: 200, lx: 16}
run: {strain: 2, target_rel_error: 1.0e-9, undrained_settle_time: 500}
output: {snapshot_every: 0}
YAML
  "$DST" run run.yaml -o real > real.out 2> real.err; code=$?
  [ $code -eq 0 ] || fail "dst run: exit $code: $(cat real.err)"
  grep -q "termination: completed" real.out || fail "not completed: $(cat real.out)"
  grep -q "warning: run.target_rel_error 1e-09 not reached: eta relative error" real.err || fail "no warning: $(cat real.err)"
  python3 -c 'import json,sys; w=json.load(open("real/summary.json"))["warnings"]; assert "not reached" in w[0], w' || fail "summary.json has no warning"
  ;;
clean_superseded)
  # dst clean --superseded removes run folders no workflow refers to, never a
  # committed one without --include-committed.
  git init -q . && git config user.email t@t && git config user.name t
  mkdir workflows
  write_family fam "[0.01, 0.02, 0.03]"; mv fam.yaml workflows/
  "$DST" make workflows/fam.yaml --results res >/dev/null || fail "make"
  old2=$(id_of res 0.02) old3=$(id_of res 0.03)
  git add -f res/runs/$old3/record.json && git commit -qm records
  write_family fam "[0.01]"; mv fam.yaml workflows/
  out=$("$DST" clean --superseded -n --results res) || fail "clean -n: $out"
  expect_in "would remove res/runs/$old2" "$out"
  expect_in "keep res/runs/$old3: it holds committed files" "$out"
  [ -d res/runs/$old2 ] || fail "-n removed a folder"
  out=$("$DST" clean --superseded --results res) || fail "clean: $out"
  expect_in "removed res/runs/$old2" "$out"
  [ ! -e res/runs/$old2 ] || fail "superseded folder not removed"
  [ -d res/runs/$old3 ] || fail "a committed folder was removed"
  [ -d res/runs/$(id_of res 0.01) ] || fail "a referenced folder was removed"
  "$DST" clean --superseded --results res --include-committed >/dev/null || fail "clean --include-committed"
  [ ! -e res/runs/$old3 ] || fail "--include-committed kept the committed folder"
  [ "$(ls res/runs | wc -l)" -eq 1 ] || fail "expected one run folder left"
  echo 'family: [' > workflows/broken.yaml
  out=$("$DST" clean --superseded --results res 2>&1); code=$?
  [ $code -eq 2 ] || fail "a broken workflow: exit $code"
  rm workflows/broken.yaml
  # Without --results, each workflow's declared folder (results: DIR) is the one
  # cleaned, as dst make chooses it.
  cat > workflows/declared.yaml <<YAML
workflow: declared
results: res2
targets:
  fam: {family: fam.yaml}
YAML
  "$DST" make workflows/declared.yaml >/dev/null || fail "make into the declared folder"
  kept=$(id_of res2 0.01)
  [ -n "$kept" ] && [ -d "res2/runs/$kept" ] || fail "no run in res2"
  mkdir -p res2/runs/0000000000000000
  out=$("$DST" clean --superseded -n workflows/declared.yaml) || fail "clean -n (declared folder): $out"
  expect_in "results folder: res2 (results: in workflows/declared.yaml:2:10)" "$out"
  expect_in "would remove res2/runs/0000000000000000" "$out"
  out=$("$DST" clean --superseded workflows/declared.yaml) || fail "clean (declared folder): $out"
  expect_in "removed res2/runs/0000000000000000" "$out"
  [ -d "res2/runs/$kept" ] || fail "a referenced folder in res2 was removed"
  [ ! -e res/runs/0000000000000000 ] && [ ! -e res2/runs/0000000000000000 ] || fail "the superseded folder is still there"
  ;;
broken_folder)
  # Records that are not regular files (a FIFO, a directory) are rejected with
  # their path, nothing hangs, and -k goes on past the broken run folder.
  write_family fam "[0.01, 0.02, 0.03]"
  "$DST" make fam.yaml --results res >/dev/null || fail "first make"
  expect_calls 3
  set -- res/runs/*/
  fifo_run=${1%/} dir_run=${2%/}
  rm "$fifo_run/record.json" && mkfifo "$fifo_run/record.json"
  rm "$dir_run/record.json" && mkdir -p "$dir_run/record.json/inside"
  out=$(timeout 60 "$DST" status fam.yaml --results res --explain 2>&1)
  [ $? -ne 124 ] || fail "dst status hung on a FIFO record"
  expect_in "$dir_run/record.json: a directory, not a regular file" "$out"
  expect_in "$fifo_run/record.json: a FIFO, not a regular file" "$out"
  out=$(timeout 60 "$DST" make fam.yaml --results res -k 2>&1)
  rc=$?
  [ $rc -ne 124 ] || fail "dst make hung on a FIFO record"
  [ $rc -ne 0 ] || fail "dst make should fail on a record that is a directory: $out"
  expect_calls 2
  expect_in "$dir_run/record.json" "$out"
  [ -f "$fifo_run/record.json" ] || fail "the FIFO record was not replaced by a real one"
  ;;
results_folder)
  # A workflow's `results: DIR` is the folder used without --results, relative to
  # the current directory (not to the workflow's folder); --results overrides it;
  # -n, --explain and dst status name the folder used on one line.
  mkdir flows
  (cd flows && write_family fam "[0.01, 0.02]")
  cat > flows/wf.yaml <<'YAML'
workflow: wf
results: declared/
targets:
  fam: {family: fam.yaml}
YAML
  out=$("$DST" make flows/wf.yaml -n) || fail "dry run: $out"
  expect_in "results folder: declared (results: in flows/wf.yaml:2:10)" "$out"
  [ ! -e declared ] || fail "a dry run created the declared folder"
  "$DST" make flows/wf.yaml >/dev/null || fail "make into the declared folder"
  expect_calls 2
  [ -s declared/fam/table.csv ] || fail "the table is not in the declared folder"
  [ ! -e results ] && [ ! -e flows/declared ] || fail "wrote outside the declared folder"
  out=$("$DST" status flows/wf.yaml) || fail "status: $out"
  expect_in "results folder: declared (results: in flows/wf.yaml:2:10)" "$out"
  [ "$(grep -c 'results folder' <<<"$out")" -eq 1 ] || fail "status names the folder more than once: $out"
  expect_in "fam                          2     2" "$out"
  out=$("$DST" make flows/wf.yaml --explain) || fail "explain: $out"
  expect_in "results folder: declared (results: in" "$out"
  expect_in "every run has a valid record.json" "$out"
  expect_calls 0
  out=$("$DST" find flows/wf.yaml control.J=0.01) || fail "find: $out"
  expect_in "done    declared/runs/" "$out"
  # --results overrides the declaration.
  out=$("$DST" make flows/wf.yaml --results other -n --explain) || fail "dry run --results: $out"
  expect_in "results folder: other (--results)" "$out"
  expect_in "2 to run" "$out"
  "$DST" make flows/wf.yaml --results other >/dev/null || fail "make --results other"
  expect_calls 2
  [ -s other/fam/table.csv ] || fail "--results did not override the declared folder"
  # Without a declaration: results/.
  sed -i '/^results:/d' flows/wf.yaml
  out=$("$DST" make flows/wf.yaml -n) || fail "dry run without results: $out"
  expect_in "results folder: results (default)" "$out"
  # A declared folder whose run files would pass PATH_MAX names the workflow's line.
  long=$(printf 'd%.0s' $(seq 200))
  sed -i "2i results: $long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long/$long" flows/wf.yaml
  out=$("$DST" make flows/wf.yaml -n 2>&1); code=$?
  [ $code -eq 2 ] || fail "a declared folder too long: exit $code: $out"
  expect_in "flows/wf.yaml:2:10: results: a run's longest file" "$out"
  # The repository's workflows: quick data never go to the committed results/.
  out=$("$DST" make "$SRC/workflows/quick.yaml" -n --no-runs) || fail "quick dry run: $out"
  expect_in "results folder: results-quick (results: in $SRC/workflows/quick.yaml:" "$out"
  out=$("$DST" status "$SRC/workflows/paper.yaml" 2>&1)
  expect_in "results folder: results (results: in $SRC/workflows/paper.yaml:" "$out"
  [ ! -e results-quick ] || fail "a dry run of quick.yaml created results-quick/"
  ;;
fit_stamp_portable)
  # A fit target's stamp keys it on the fitter's source (fitter_source), not on
  # the dst binary's bytes: another binary built from the same sources finds it
  # up to date; a stamp of other sources, or an old one keyed on the binary
  # ("program"), is stale with its reason.
  cat > bin.yaml <<'YAML'
family: bin
protocol: binary
base:
  system: {n: 200, lx: 16}
  run: {strain: 3}
values:
  frictional_fraction: [0, 0.25, 0.5, 0.75, 1]
  J: [0.01, 0.02, 0.04, 0.08]
YAML
  cat > wf.yaml <<'YAML'
workflow: wf
targets:
  bin: {family: bin.yaml}
  bfit: {fit: binary, tables: [bin], args: [--allow-undetermined]}
YAML
  out=$("$DST" make wf.yaml --results res -j 2 2>&1) || fail "make: $out $(cat res/.logs/bfit.log 2>/dev/null)"
  expect_calls 20
  [ -s res/fits/bfit.json ] || fail "no fit"
  grep -q '"fitter_source": "[0-9a-f]\{64\}"' res/.stamps/bfit.json || fail "no fitter_source in the stamp: $(cat res/.stamps/bfit.json)"
  grep -q '"program"' res/.stamps/bfit.json && fail "the stamp still holds the binary's hash"
  out=$("$DST" make wf.yaml --results res -n --explain)
  expect_in "target bfit is up to date" "$out"
  # Other bytes, same sources: a copy of dst with a byte appended.
  mkdir other_build && cp "$DST" other_build/dst && printf 'x' >> other_build/dst
  cmp -s "$DST" other_build/dst && fail "the copy should differ"
  out=$(other_build/dst make wf.yaml --results res -n --explain) || fail "the copy: $out"
  expect_in "target bfit is up to date" "$out"
  # The same program under another file name (a versioned copy, dst-1.2): the
  # fitter's version is its source hash, not what the binary is called.
  cp "$DST" other_build/dst-renamed
  out=$(other_build/dst-renamed make wf.yaml --results res -n --explain) || fail "the renamed copy: $out"
  expect_in "target bfit is up to date" "$out"
  cp res/.stamps/bfit.json good_stamp.json
  # A stamp written from other fitter sources.
  /usr/bin/python3 - res/.stamps/bfit.json <<'PY'
import json, sys
stamp = json.load(open(sys.argv[1])); stamp["fitter_source"] = "0" * 64
json.dump(stamp, open(sys.argv[1], "w"))
PY
  out=$("$DST" make wf.yaml --results res -n --explain)
  expect_in "would build target bfit: the fitter's source changed (fitter_source 000000000000 → " "$out"
  # A stamp of an older dst, keyed on its binary's bytes.
  /usr/bin/python3 - res/.stamps/bfit.json <<'PY'
import json, sys
stamp = json.load(open(sys.argv[1])); del stamp["fitter_source"]; stamp["program"] = "ab" * 32
json.dump(stamp, open(sys.argv[1], "w"))
PY
  out=$("$DST" make wf.yaml --results res -n --explain) || fail "an old stamp: $out"
  expect_in "would build target bfit: its stamp was written by an older dst, keyed on that binary's bytes (\"program\")" "$out"
  out=$("$DST" status wf.yaml --results res)
  expect_in "stale: its stamp was written by an older dst" "$out"
  "$DST" make wf.yaml --results res >/dev/null || fail "rebuild from an old stamp"
  expect_calls 0
  cmp -s res/.stamps/bfit.json good_stamp.json || fail "the rebuilt stamp differs from the first one"
  ;;
clone_up_to_date)
  # A fresh clone (another path, the same sources) finds the targets that a build
  # of those sources made up to date: the stamps hold nothing of the checkout's
  # path or the binary's bytes.
  if git -C "$SRC" rev-parse --git-dir >/dev/null 2>&1; then
    git clone -q "$SRC" first || fail "git clone"
    git clone -q "$SRC" second || fail "git clone"
  else  # a source tarball: copies at two paths
    mkdir first second
    cp -a "$SRC/workflows" "$SRC/scripts" first/ && cp -a "$SRC/workflows" "$SRC/scripts" second/
  fi
  out=$(cd first && "$DST" make workflows/quick.yaml binary_fit -j 2 2>&1) || fail "make in the first clone: $out"
  expect_calls 25
  [ -s first/results-quick/fits/quick_binary.json ] || fail "no fit in the first clone's results-quick/"
  cp -a first/results-quick second/
  out=$(cd second && "$DST" make workflows/quick.yaml binary_fit -n --no-runs --explain 2>&1) || fail "dry run in the second clone: $out"
  expect_in "results folder: results-quick (results: in workflows/quick.yaml:" "$out"
  expect_in "target binary_fit is up to date" "$out"
  expect_in "every run has a valid record.json" "$out"
  # The committed results/ of the clone are read without error, whatever their
  # stamps' vintage (stale or not).
  if [ -d second/results/.stamps ]; then
    out=$(cd second && "$DST" make workflows/paper.yaml -n --no-runs --explain 2>&1) || fail "paper dry run in a clone: $out"
    expect_in "results folder: results (results: in workflows/paper.yaml:" "$out"
    # The committed fits, predictions and figures are current (issue 22): runs
    # --no-runs leaves out change no table, so nothing downstream "will change".
    for t in binary_fit clm_fit flow_curves_pd figures; do expect_in "target $t is up to date" "$out"; done
    # No committed run is stale through its warm-start source: a record made from a
    # source that was redone since (a re-made record whose hash its dependents do not
    # name) would make a clone redo the whole chain below it.
    out=$(cd second && "$DST" make workflows/paper.yaml -n --explain 2>&1) || fail "paper dry run with runs in a clone: $out"
    if grep -q "was redone since it ran" <<<"$out"; then
      fail "committed runs stale through their warm-start source: $(grep "was redone since it ran" <<<"$out" | head -5)"
    fi
  fi
  expect_calls 0
  ;;
cost_estimate)
  # dst make -n (and a real make, at its start) says what the runs to do cost, from
  # the finished runs' records: a run's replica group, else its family at the same
  # J, else no estimate; a run that goes on from a shorter one, its extra shear.
  cost_family() {  # strain seed-list
    cat > fam.yaml <<YAML
family: fam
protocol: const_fcl_pd
base:
  system: {n: 200, lx: 16}
  run: {strain: $1}
values:
  fcl: [0.1, 0.2]
  J: [0.01, 0.02, 0.05]
  system.seed: $2
YAML
  }
  set_cpu() {  # the fake runner records no CPU time: 120 s per 0.01 of J, times the seed
    python3 - res <<'PY'
import glob, json, re, sys
for path in glob.glob(sys.argv[1] + "/runs/*/record.json"):
    record = json.load(open(path))
    J = float(re.search(r"\n  J: (\S+)", record["resolved_yaml"]).group(1))
    seed = int(re.search(r"\n  seed: (\d+)", record["resolved_yaml"]).group(1))
    record["summary"]["cpu_seconds"] = round(J * 1.2e4) * seed
    json.dump(record, open(path, "w"), indent=2)
PY
  }
  cost_family 3 "[1, 2]"
  sed -i 's/J: \[0.01, 0.02, 0.05\]/J: [0.01, 0.02]/; s/fcl: \[0.1, 0.2\]/fcl: 0.1/' fam.yaml
  "$DST" make fam.yaml --results res >/dev/null || fail "first make"
  expect_calls 4
  set_cpu
  # 14 runs to do: seed 3 of the two finished state points (their replicas' medians,
  # 180 and 360 s), fcl 0.2 at J 0.01 and 0.02 (the family's medians there, 180 and
  # 360 s, 3 seeds each), and J 0.05 (nothing finished there): 36 min.
  cost_family 3 "[1, 2, 3]"
  out=$("$DST" make fam.yaml --results res -n) || fail "dry run: $out"
  expect_in "fam: 18 run(s) in 1 target(s); 4 up to date, 14 to run" "$out"
  expect_in "fam: the 14 runs to do cost about 36 CPU min (estimated for 8 from finished runs: 2 from their replica group, 6 from their family at the same J; 6 have no estimate)" "$out"
  out=$("$DST" make fam.yaml --results res -n --explain) || fail "dry run --explain: $out"
  expect_in "fcl=0.1 J=0.02 system.seed=3): never run (no results/runs/<id>/); costs about 6 CPU min (the median of 2 finished runs of its replica group)" "$out"
  expect_in "fcl=0.2 J=0.01 system.seed=2): never run (no results/runs/<id>/); costs about 3 CPU min (the median of 2 finished runs of its family at J=0.01)" "$out"
  expect_in "fcl=0.2 J=0.05 system.seed=1): never run (no results/runs/<id>/); no cost estimate (no finished run of its family at J=0.05)" "$out"
  expect_calls 0
  out=$("$DST" make fam.yaml --results res 2>&1) || fail "second make: $out"
  [ "$(head -1 <<<"$out")" = "fam: the 14 runs to do cost about 36 CPU min (estimated for 8 from finished runs: 2 from their replica group, 6 from their family at the same J; 6 have no estimate)" ] ||
    fail "a make should say what its runs cost before they start: $out"
  expect_calls 14
  # A longer run.strain: every run goes on from its shorter run, and costs 2/3 of
  # that run's CPU time (2 more strain after 3): 2/3 of (120 + 240 + 600) x (1 + 2 + 3) x 2 s.
  set_cpu
  cost_family 5 "[1, 2, 3]"
  out=$("$DST" make fam.yaml --results res -n --explain) || fail "dry run of longer runs: $out"
  expect_in "fam: the 18 runs to do cost about 2.13 CPU h (estimated for 18 from finished runs: 18 from the shorter run they go on from (its extra shear only))" "$out"
  short=$(python3 - res <<'PY'
import glob, json, sys
for path in glob.glob(sys.argv[1] + "/runs/*/record.json"):
    r = json.load(open(path))
    if "\n  J: 0.05\n" in r["resolved_yaml"] and "\n  seed: 3\n" in r["resolved_yaml"] and "fcl: 0.2\n" in r["resolved_yaml"]:
        print(r["id"])
PY
)
  [ -n "$short" ] || fail "no record of fcl 0.2, J 0.05, seed 3"
  expect_in "fcl=0.2 J=0.05 system.seed=3): never run (no results/runs/<id>/); differs from the stored record $short: run.strain: 3 → 5; goes on from $short; costs about 20 CPU min (the extra strain 2 beyond $short, at that run's CPU time per strain)" "$out"
  expect_calls 0
  ;;
end_states)
  # A chain whose runs kept only record.json and end_state.h5 (a fresh clone, a
  # purged scratch) extends by the new run alone, warm-started from its
  # neighbour's end state; a source with neither file (or a damaged end state)
  # runs again, as before end states. No id changes either way.
  write_chain fam "[0.02, 0.03]"
  "$DST" make fam.yaml --results res >/dev/null || fail "first make"
  expect_calls 2
  for d in res/runs/*; do [ -e "$d/end_state.h5" ] || fail "no end_state.h5 in $d"; done
  ids_before=$(ls res/runs | sort)
  rm res/runs/*/run.h5
  mid=$(id_of res 0.02)
  write_chain fam "[0.01, 0.02, 0.03]"
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "2 up to date, 1 to run" "$out"
  expect_in "J=0.01): never run (no results/runs/<id>/); warm-starts from the end_state.h5 of $mid" "$out"
  "$DST" make fam.yaml --results res >/dev/null || fail "extending make"
  grep -q " $WORK/res/runs/$mid/end_state.h5\$" calls.log || fail "not started from $mid's end state: $(cat calls.log)"
  expect_calls 1
  low=$(id_of res 0.01)
  [ "$(ls res/runs | grep -v "^$low\$" | sort)" = "$ids_before" ] || fail "ids changed: $(ls res/runs)"
  grep -q "end_state.h5" res/runs/$low/record.json && fail "the record names the file it started from"
  # With run.h5 back, run.h5 is used (the same state).
  cp res/runs/$low/end_state.h5 res/runs/$low/run.h5
  write_chain fam "[0.005, 0.01, 0.02, 0.03]"
  "$DST" make fam.yaml --results res >/dev/null || fail "make from run.h5"
  grep -q " $WORK/res/runs/$low/run.h5\$" calls.log || fail "not started from $low's run.h5: $(cat calls.log)"
  expect_calls 1
  # Neither file: the source runs again (a forced attempt beside its record), then the new run.
  lowest=$(id_of res 0.005)
  rm res/runs/$lowest/run.h5 res/runs/$lowest/end_state.h5
  write_chain fam "[0.002, 0.005, 0.01, 0.02, 0.03]"
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "3 up to date, 2 to run" "$out"
  expect_in "would run $lowest (fam fcl=0.1 J=0.005): it has neither run.h5 nor end_state.h5; one is needed to warm-start" "$out"
  "$DST" make fam.yaml --results res >/dev/null || fail "make after both files were lost"
  expect_calls 2
  # A damaged end state never starts a run: its source runs again too.
  newest=$(id_of res 0.002)
  rm res/runs/$newest/run.h5
  head -c 100 res/runs/$newest/end_state.h5 > cut.h5 && mv cut.h5 res/runs/$newest/end_state.h5
  write_chain fam "[0.001, 0.002, 0.005, 0.01, 0.02, 0.03]"
  out=$("$DST" make fam.yaml --results res -n --explain)
  expect_in "would run $newest (fam fcl=0.1 J=0.002): it has no run.h5 and its end_state.h5 is damaged" "$out"
  expect_in "4 up to date, 2 to run" "$out"
  expect_calls 0
  # Outside warm-start families no run starts from another: a finished run keeps
  # no end state (it would be committed for nothing; run.h5 holds the same).
  write_family plain "[0.02, 0.03]"
  "$DST" make plain.yaml --results res2 >/dev/null || fail "make of a family without warm_start"
  expect_calls 2
  for d in res2/runs/*; do
    [ -e "$d/record.json" ] || fail "no record in $d"
    [ -e "$d/end_state.h5" ] && fail "a run of a family without warm_start kept $d/end_state.h5"
  done
  ;;
end_states_real)
  # The real engine: every finished run leaves end_state.h5 beside run.h5; dst make
  # writes the missing one of a done run from its run.h5 (and -n writes nothing); a
  # chain then extends from end states alone, to the bits of a straight chain with
  # every run.h5; --continue-from a folder with only an end state is refused.
  unset DST_RUNNER
  chain() {  # J-list
    cat > chain.yaml <<YAML
family: chain
protocol: const_fcl_pd
warm_start: along J
base:
  system: {n: 120, lx: 12, seed: 7}
  run: {strain: 1, settle_strain: 0.2, settle_time: 200, undrained_settle_time: 0, transient: 0.2,
        sample_every: 0.02, checkpoint_every: 0.25}
values:
  fcl: 0.1
  J: $1
YAML
  }
  chain "[0.02, 0.04]"
  "$DST" make chain.yaml --results res > a.log 2>&1 || fail "first make: $(cat a.log)"
  high=$(id_of res 0.04) mid=$(id_of res 0.02)
  for id in $high $mid; do [ -s res/runs/$id/end_state.h5 ] || fail "the engine wrote no end_state.h5 for $id"; done
  mv res/runs/$high/end_state.h5 engine_end_state.h5
  out=$("$DST" make chain.yaml --results res -n --explain 2>&1) || fail "dry run: $out"
  expect_in "would write end_state.h5 of 1 done run(s) from their run.h5: $high" "$out"
  [ -e res/runs/$high/end_state.h5 ] && fail "a dry run wrote an end state"
  out=$("$DST" make chain.yaml --results res 2>&1) || fail "make: $out"
  expect_in "wrote end_state.h5 of 1 done run(s) from their run.h5" "$out"
  expect_in "all 2 run(s) up to date" "$out"
  /usr/bin/python3 - engine_end_state.h5 res/runs/$high/end_state.h5 <<'PY' || fail "the end state dst make wrote is not the engine's"
import sys
import h5py, numpy
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
names = []
a.visit(names.append)
for name in names + ["/"]:
    for key, value in a[name].attrs.items():
        if (name, key) in (("/", "content_checksum"), ("h5md/creator", "version")):
            continue  # the writer's
        assert numpy.array_equal(numpy.asarray(value), numpy.asarray(b[name].attrs[key])), (name, key)
    if isinstance(a[name], h5py.Dataset):
        assert numpy.array_equal(a[name][()], b[name][()]), name
PY
  # A fresh clone: records and end states only. The new run starts from its
  # neighbour's end state, and equals the run of a chain that had every run.h5.
  rm res/runs/*/run.h5
  chain "[0.01, 0.02, 0.04]"
  out=$("$DST" make chain.yaml --results res -n --explain 2>&1)
  expect_in "2 up to date, 1 to run" "$out"
  expect_in "warm-starts from the end_state.h5 of $mid" "$out"
  "$DST" make chain.yaml --results res > b.log 2>&1 || fail "extending make: $(cat b.log)"
  expect_in "runs: 1 done, 0 failed" "$(cat b.log)"
  low=$(id_of res 0.01)
  grep -qF "from: \"$WORK/res/runs/$mid/end_state.h5\"" res/runs/$low/run.yaml || fail "not warm-started from the end state: $(cat res/runs/$low/run.yaml)"
  "$DST" make chain.yaml --results straight > c.log 2>&1 || fail "straight make: $(cat c.log)"
  [ -e straight/runs/$low/record.json ] || fail "the straight chain has no run $low: the id depends on the file"
  grep -qF "from: \"$WORK/straight/runs/$mid/run.h5\"" straight/runs/$low/run.yaml || fail "the straight chain did not use run.h5"
  python3 - res/runs/$low/record.json straight/runs/$low/record.json <<'PY' || fail "warm starts from end_state.h5 and from run.h5 differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["resolved_yaml"] == b["resolved_yaml"] and a["warm_start_from"] == b["warm_start_from"]
for key in ("phi", "phi_err", "eta", "eta_err", "mu", "mu_err", "chi_f", "z", "pressure", "strain", "steps",
            "samples", "transient_strain"):
    assert a["summary"][key] == b["summary"][key], (key, a["summary"][key], b["summary"][key])
PY
  # Going on from a folder that kept only its end state needs its run.h5.
  sed -e 's/strain: 1$/strain: 1.5/' -e 's#/run.h5"$#/end_state.h5"#' res/runs/$mid/run.yaml > longer.yaml
  grep -q 'end_state.h5"$' longer.yaml || fail "longer.yaml does not start from an end state: $(cat longer.yaml)"
  "$DST" run longer.yaml -o byhand --continue-from res/runs/$mid > d.log 2>&1
  [ $? -eq 2 ] || fail "--continue-from an end state must exit 2: $(cat d.log)"
  grep -qF "has no run.h5, only end_state.h5: going on from a run needs its full run.h5" d.log || fail "unclear message: $(cat d.log)"
  [ -e byhand/run.h5 ] && fail "a refused continuation wrote a run"
  # dst show names what it needs.
  "$DST" show res/runs/$mid/end_state.h5 > e.log 2>&1 && fail "dst show read an end state"
  grep -qF "an end state" e.log || fail "dst show: $(cat e.log)"
  ;;
*) fail "unknown scenario" ;;
esac
echo "ok [$SCENARIO]"
