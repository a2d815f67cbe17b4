#!/usr/bin/env bash
# `dst make --backend slurm` and `dst status` against a real one-machine Slurm
# started here (munged, slurmctld, slurmd as root, private ports, sockets and
# state under a temp dir). Exits 77 (ctest: skipped) where Slurm or munge is not
# installed or we are not root; installs nothing itself.
# Usage: slurm_test.sh DST_BINARY SOURCE_DIR [SCENARIO]
#   workflow    (default) the quick workflow with the fake runner: submit, a
#               blown-up task, resubmission of only its runs, nothing left to do
#   cancel      one array task scancel'ed while its (real engine) run is in
#               progress: that run is not done and not in a --no-runs table; a
#               resubmission resumes it from its checkpoint and completes it (~45 s)
#   time_limit  a task killed by its --time 1 limit: the run is not done; a
#               resubmission with a longer limit completes it (~2.5 min)
set -uo pipefail
DST=$1 SRC=$2 SCENARIO=${3:-workflow}
SKIP=77
case $SCENARIO in workflow|cancel|time_limit) ;; *) echo "unknown scenario $SCENARIO"; exit 2 ;; esac

for tool in slurmctld slurmd sbatch squeue sinfo scontrol munged; do
  if ! command -v "$tool" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$tool" ]; then
    echo "SKIP: $tool is not installed (apt-get install slurmctld slurmd slurm-client munge)"
    exit $SKIP
  fi
done
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: the one-machine Slurm test runs its daemons as root"
  exit $SKIP
fi
if ! id munge >/dev/null 2>&1; then
  echo "SKIP: no munge user (the munge package creates it)"
  exit $SKIP
fi
export PATH=$PATH:/usr/sbin

WORK=$(mktemp -d /tmp/dst-slurm-test.XXXXXX)
chmod 755 "$WORK"
PIDS=()
cleanup() {
  # Stop exactly the daemons this script started, by their pid files.
  for pidfile in "$WORK/slurmd.pid" "$WORK/slurmctld.pid" "$WORK/munge/munged.pid"; do
    [ -s "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null
  done
  # and, by pid, any process of ours still working in $WORK (an engine that
  # outlived its killed task: proctrack/linuxproc does not track orphans)
  local procs pid
  procs=$(ps -eo pid=,args=)
  for pid in $(awk -v w="$WORK/" 'index($0, w) {print $1}' <<<"$procs"); do
    kill "$pid" 2>/dev/null
  done
  sleep 1
  rm -rf "$WORK"
}
trap cleanup EXIT
fail() {
  echo "FAIL [$SCENARIO]: $*"
  for log in slurmctld.log slurmd.log munge/munged.log; do
    [ -f "$WORK/$log" ] && { echo "--- $log"; tail -20 "$WORK/$log"; }
  done
  exit 1
}

# munge: a private key (owned by munge, 0400), socket and pid file, run as munge.
mkdir -p "$WORK/munge"
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
mkdir -p "$WORK/munge-run"   # the socket's folder must be searchable by every client
chown -R munge:munge "$WORK/munge" "$WORK/munge-run"
chmod 700 "$WORK/munge"
chmod 755 "$WORK/munge-run"
chmod 400 "$WORK/munge/munge.key"
SOCKET=$WORK/munge-run/munge.socket
runuser -u munge -- /usr/sbin/munged --key-file="$WORK/munge/munge.key" --socket="$SOCKET" \
  --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/munge/munged.log" \
  --seed-file="$WORK/munge/munged.seed" || fail "munged did not start"

HOST=$(hostname -s)
MEM_MB=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
PORT_BASE=$((17000 + RANDOM % 2000))
mkdir -p "$WORK/state" "$WORK/spool"
cat > "$WORK/slurm.conf" <<CONF
ClusterName=dsttest
SlurmctldHost=$HOST
SlurmctldPort=$PORT_BASE
SlurmdPort=$((PORT_BASE + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
# A cancelled or timed-out task gets SIGTERM, then SIGKILL 5 s later (default 30 s);
# a task is killed as soon as slurmctld sees its limit passed (checked every 30 s).
KillWait=5
OverTimeLimit=0
NodeName=$HOST CPUs=2 RealMemory=$MEM_MB State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$WORK/slurm.conf
slurmctld -c -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 60); do
  sinfo -h -o %t 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %t | grep -q idle || fail "node never became idle: $(sinfo 2>&1)"
echo "slurm up on $HOST (ports $PORT_BASE/$((PORT_BASE + 1)))"

cd "$WORK"

# ---------------------------------------------------------------------------
# Helpers of the cancel and time_limit scenarios (the real engine, no fake).

# Seconds per unit strain of the scenarios' system, measured here with a direct
# `dst run` (this machine, this load), so a run can be sized in seconds.
seconds_per_strain() {
  cat > calibrate.yaml <<'YAML'
system: {n: 120, lx: 12, seed: 9}
friction: {model: clm, fcl: 0.1}
control: {mode: pressure, J: 2.0e-2}
run: {strain: 30, settle_strain: 0.1, settle_time: 0, undrained_settle_time: 0, transient: 1, sample_every: 0.5, checkpoint_every: 0}
output: {snapshot_every: 0}
YAML
  "$DST" run calibrate.yaml -o calibrate -q >/dev/null 2>&1 || return 1
  python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); print(s["wall_seconds"] / s["strain"])' \
    calibrate/summary.json
}
# strain_for SECONDS: the strain of a run lasting about SECONDS (at least 20).
strain_for() { python3 -c 'import math, sys; print(max(20, math.ceil(float(sys.argv[1]) / float(sys.argv[2]))))' "$1" "$RATE"; }

# write_family NAME STRAIN SEEDS: one const_fcl_pd run per seed, checkpointing
# every 1/40 of its strain.
write_family() {
  cat > "$1.yaml" <<YAML
family: $1
protocol: const_fcl_pd
base:
  system: {n: 120, lx: 12}
  run: {strain: $2, settle_strain: 0.1, settle_time: 0, undrained_settle_time: 0, transient: 1, sample_every: 0.5, checkpoint_every: $(($2 / 40 + 1))}
  output: {snapshot_every: 0}
values:
  fcl: 0.1
  J: 2.0e-2
  system.seed: $3
YAML
}

# A family table's state as its table.json says it: the partial reason, or "complete";
# the CSV itself is plain (header first, no '#' line: docs/workflows.md, "Tables").
table_state() {
  grep -q '^#' "$1/table.csv" && fail "$1/table.csv has a '#' line: $(head -3 "$1/table.csv")"
  python3 -c 'import json, sys; m = json.load(open(sys.argv[1])); print(m["partial_reason"] if m["partial"] else "complete")' "$1/table.json"
}
job_of() { sed -n 's/^submitted job array \([0-9]*\) .*/\1/p' <<<"$1"; }
manifest_of() { sed -n 's/.*; manifest \(.*\)$/\1/p' <<<"$1"; }
# run_of MANIFEST TASK: the id of the (only) run of array task TASK
run_of() { python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["tasks"][int(sys.argv[2])][0]["id"])' "$1" "$2"; }
state_of() { squeue -h -j "$1" -o %T 2>/dev/null; }   # JOB_TASK: its state while the queue lists it
# wait_gone JOB SECONDS: until no task of JOB is pending, running or completing
wait_gone() {
  for _ in $(seq "$2"); do
    [ -z "$(squeue -h -r -j "$1" -t PD,CF,R,CG,S -o %i 2>/dev/null)" ] && return 0
    sleep 1
  done
  return 1
}
# wait_running JOB_TASK SECONDS
wait_running() {
  for _ in $(seq $(($2 * 2))); do
    [ "$(state_of "$1")" = RUNNING ] && return 0
    sleep 0.5
  done
  return 1
}
# The family's row of `dst status`: "NAME RUNS DONE RUNNING FAILED PARTIAL MISSING".
status_row() { "$DST" status "$1.yaml" --results res 2>&1 | awk -v f="$1" '$1 == f {print $2, $3, $4, $5, $6, $7}'; }
# wait_released RUN SECONDS: until no process holds the run's claim. The engine of
# a task killed by Slurm writes its checkpoint before it exits; `dst sweep-task`
# waits for it, but allow a moment for the processes to go.
wait_released() {
  local t
  for t in $(seq $(($2 * 4))); do
    explained=$("$DST" status "$FAMILY.yaml" --results res --explain 2>&1)
    if ! grep -Eq "^  $1 running " <<<"$explained"; then
      [ "$t" -gt 1 ] && echo "the engine of $1 exited $(((t - 1) * 25)) cs after its job"
      return 0
    fi
    sleep 0.25
  done
  return 1
}
# claim_released RUN: a killed task must release its run's claim. `dst sweep-task`
# traps SIGTERM and waits for its engine (which checkpoints and exits) so that the
# claim goes; a claim left behind names this host and, on a multi-node cluster, a
# resubmitted task on another node would take the run for still running
# (sweep/src/claim.cpp respects claims from other hosts).
claim_released() {
  [ -e "res/runs/$1/claim.lock" ] && fail "the killed task left res/runs/$1/claim.lock ($(tr '\n' ' ' < "res/runs/$1/claim.lock"))"
  return 0
}
# resubmit_completes FAMILY RUN TOTAL WAIT: `dst make --backend slurm` again sends
# that one run alone, which resumes from its checkpoint and completes; then the
# family is done (TOTAL runs) and a further make has nothing to do.
resubmit_completes() {
  local family=$1 id=$2 total=$3 wait=$4 out job status
  out=$("$DST" make "$family.yaml" --backend slurm --results res --time 10 2>&1) || fail "resubmission failed: $out"
  echo "$out"
  grep -q "(1 task(s), 1 run(s)" <<<"$out" || fail "expected run $id alone resubmitted: $out"
  job=$(job_of "$out")
  wait_gone "$job" "$wait" || fail "the resubmitted job did not end: $(squeue 2>&1)"
  [ -f "res/runs/$id/record.json" ] || fail "the resubmission did not complete the run: $(tail -5 "res/runs/$id/log.txt")"
  resumed "$id" || fail "the resubmitted run did not resume from its checkpoint: $(cat "res/runs/$id/log.txt")"
  status=$("$DST" status "$family.yaml" --results res 2>&1) || fail "status after the resubmission: $status"
  [ "$(status_row "$family")" = "$total $total 0 0 0 0" ] || fail "expected $total done: $status"
  out=$("$DST" make "$family.yaml" --backend slurm --results res 2>&1) || fail "final make failed: $out"
  grep -q "all $total run(s) up to date" <<<"$out" || fail "expected nothing to do: $out"
}
# resumed RUN: the last attempt in the run's log started from a checkpoint
# (its first progress line is a shear strain > 0, not a compaction).
resumed() {
  awk '/^# dst make/ {first = ""; next}
       first == "" && /^[a-z]+: (gap|strain) / {first = $0}
       END {split(first, w, " "); split(w[3], s, "/"); exit !(w[1] != "compaction:" && w[2] == "strain" && s[1] + 0 > 0)}' \
    "res/runs/$1/log.txt"
}

case $SCENARIO in
# ---------------------------------------------------------------------------
workflow)
export DST_RUNNER=$SRC/tests/fake_runner/fake_dst_run.py
WF=$SRC/workflows/quick.yaml
FAMILIES="const_phi binary clm_pd clm_gd d_family references"

wait_for_job() {
  for _ in $(seq 180); do
    out=$("$DST" status "$WF" --results res $FAMILIES 2>&1)
    grep -Eq "PENDING|RUNNING|CONFIGURING|COMPLETING" <<<"$out" || { echo "$out"; return 0; }
    sleep 1
  done
  fail "job did not finish: $out"
}

# 1. Submit everything; the frictionless references blow up on purpose.
out=$(FAKE_RUNNER_FAIL_IF="model: frictionless" "$DST" make "$WF" --backend slurm --results res $FAMILIES 2>&1) \
  || fail "submission failed: $out"
echo "$out"
grep -q "submitted job array" <<<"$out" || fail "no submission"
grep -q "44 run(s)" <<<"$out" || fail "expected 44 runs submitted"
grep -q "sbatch" res/slurm/*/manifest.json || fail "manifest lacks the sbatch argv"
status=$(wait_for_job) || { echo "$status"; exit 1; }
grep -q "FAILED" <<<"$status" || fail "the blown-up task should show as failed: $status"
grep -q "quick_references             4     2" <<<"$status" || fail "references should have 2 done: $status"

# 2. Resubmit: only the two failed runs go out again.
out=$("$DST" make "$WF" --backend slurm --results res $FAMILIES 2>&1) || fail "resubmission failed: $out"
echo "$out"
grep -q "2 run(s)" <<<"$out" || fail "expected only the 2 failed runs resubmitted"
status=$(wait_for_job) || { echo "$status"; exit 1; }
grep -q "FAILED" <<<"$status" && fail "still failing: $status"

# 3. Everything is done: another make submits nothing and writes the tables.
out=$("$DST" make "$WF" --backend slurm --results res $FAMILIES 2>&1) || fail "final make failed: $out"
grep -q "all 44 run(s) up to date" <<<"$out" || fail "expected nothing to do: $out"
for t in quick_const_phi quick_binary quick_clm_pd quick_clm_gd quick_d_family quick_references; do
  [ -s "res/$t/table.csv" ] || fail "no table for $t"
done

# 4. --where: the array holds only the selected runs; the others are not started.
cat > where.yaml <<'YAML'
family: where
protocol: const_fcl_pd
base:
  system: {n: 200, lx: 16}
  run: {strain: 3}
values:
  fcl: 0.1
  J: [0.001, 0.01, 0.03]
YAML
out=$("$DST" make where.yaml --backend slurm --results res_where --where 'control.J>=1e-2' 2>&1) || fail "--where submission failed: $out"
echo "$out"
grep -q "selects 2 of 3 run(s); 1 run(s) to do left out" <<<"$out" || fail "--where should select 2 of 3: $out"
grep -q "2 run(s), up to" <<<"$out" || fail "expected the 2 selected runs submitted: $out"
manifest=$(manifest_of "$out")
python3 - "$manifest" <<'PY' || fail "the manifest holds a run --where leaves out: $(cat "$manifest")"
import json, sys
runs = [run for task in json.load(open(sys.argv[1]))["tasks"] for run in task]
sys.exit(0 if len(runs) == 2 else 1)
PY
wait_gone "$(job_of "$out")" 120 || fail "the --where job did not end: $(squeue 2>&1)"
[ "$(ls res_where/runs/*/record.json | wc -l)" -eq 2 ] || fail "expected 2 records: $(ls res_where/runs/*)"
for record in res_where/runs/*/record.json; do
  grep -qE '^  J: 0\.0[13]$' "$(dirname "$record")/run.yaml" || fail "a record of a run --where leaves out: $record"
done
echo "ok: slurm backend"
;;

# ---------------------------------------------------------------------------
cancel)
unset DST_RUNNER
RATE=$(seconds_per_strain) || fail "the calibration run failed"
STRAIN=$(strain_for 20)
echo "calibration: $RATE s per strain; runs of strain $STRAIN (~20 s)"
FAMILY=cx
write_family cx "$STRAIN" "[1, 2]"

# 1. Two runs, one per array task, both running at once.
out=$("$DST" make cx.yaml --backend slurm --results res --max-parallel 2 --time 10 2>&1) || fail "submission failed: $out"
echo "$out"
grep -q "(2 task(s), 2 run(s)" <<<"$out" || fail "expected 2 tasks of 1 run"
job=$(job_of "$out") manifest=$(manifest_of "$out")
[ -n "$job" ] && [ -f "$manifest" ] || fail "no job id or manifest in: $out"
kept=$(run_of "$manifest" 0) cancelled=$(run_of "$manifest" 1)
wait_running "${job}_1" 60 || fail "task 1 never ran: $(squeue 2>&1)"

# 2. Once task 1's run is shearing (its first checkpoint is written), scancel that task.
for _ in $(seq 240); do [ -f "res/runs/$cancelled/checkpoint.h5" ] && break; sleep 0.25; done
[ -f "res/runs/$cancelled/checkpoint.h5" ] || fail "task 1's run wrote no checkpoint in 60 s"
[ -f "res/runs/$cancelled/record.json" ] && fail "the run finished before it could be cancelled (calibration off?)"
status=$("$DST" status cx.yaml --results res --explain 2>&1)
grep -Eq "^  $cancelled running " <<<"$status" || fail "status should show the run running before the cancel: $status"
scancel "${job}_1" || fail "scancel failed"
echo "cancelled task ${job}_1 (run $cancelled) in progress"
wait_gone "$job" 120 || fail "the job did not end: $(squeue 2>&1)"
wait_released "$cancelled" 30 || fail "the cancelled run is still running 30 s after its job: $(ps -eo pid,args | grep -F "$cancelled")"
claim_released "$cancelled"

# 3. The cancelled run is not done anywhere (no record, not counted by status,
#    not in a --no-runs table); the other one is.
[ -f "res/runs/$cancelled/record.json" ] && fail "the cancelled run has a record.json"
[ -f "res/runs/$kept/record.json" ] || fail "the task that was not cancelled did not complete"
status=$("$DST" status cx.yaml --results res --explain 2>&1) && fail "status exits 0 with a cancelled run: $status"
echo "$status"
[ "$(status_row cx)" = "2 1 0 0 1 0" ] || fail "status should count 1 done and the cancelled run partial: $status"
grep -Eq "slurm job $job: 2 task\(s\): .*1 COMPLETED" <<<"$status" && grep -Eq "1 (FAILED|CANCELLED)" <<<"$status" \
  || fail "status should show task 1 failed or cancelled: $status"
grep -q "failed task(s) 1;" <<<"$status" || fail "status should name task 1 as failed: $status"
out=$("$DST" make cx.yaml --results res --no-runs 2>&1) || fail "make --no-runs failed: $out"
grep -q "^$cancelled," res/cx/table.csv && fail "the --no-runs table includes the cancelled run: $(cat res/cx/table.csv)"
[ "$(table_state res/cx)" = "1 of 2 runs done (dst make --no-runs)" ] || fail "the --no-runs table is not marked partial: $(cat res/cx/table.json)"
grep -q "^$kept," res/cx/table.csv || fail "the --no-runs table lacks the done run"
# and it was Slurm's cancel that stopped it, the engine keeping its checkpoint
grep -q "CANCELLED" "$(dirname "$manifest")/task-1.out" || fail "task 1's log has no CANCELLED: $(cat "$(dirname "$manifest")/task-1.out")"
grep -q "interrupted by a signal; the checkpoint was written" "res/runs/$cancelled/log.txt" \
  || fail "the engine did not stop cleanly on scancel's SIGTERM: $(tail -5 "res/runs/$cancelled/log.txt")"

# 4. A resubmission sends only the cancelled run, resumes it from its checkpoint, completes it.
resubmit_completes cx "$cancelled" 2 180
[ "$(table_state res/cx)" = complete ] || fail "the final table is still partial: $(cat res/cx/table.json)"
# the two runs differ only in system.seed: replicas, one row with replicas = 2 (docs/workflows.md, Tables)
python3 - "$cancelled" "$kept" res/cx/table.csv <<'PY' || fail "the final table lacks a run: $(cat res/cx/table.csv)"
import csv, sys
ids = set(sys.argv[1:3])
rows = [r for r in csv.DictReader(open(sys.argv[3])) if r["run_id"] in ids]
sys.exit(0 if len(rows) == 1 and rows[0]["replicas"] == "2" else 1)
PY
echo "ok: a cancelled Slurm task leaves its run not done; a resubmission completes it"
;;

# ---------------------------------------------------------------------------
time_limit)
unset DST_RUNNER
RATE=$(seconds_per_strain) || fail "the calibration run failed"
# Slurm kills a task 60-90 s after it starts for --time 1 (its limit is checked
# every 30 s); the run must last clearly longer, and its remainder is resumed.
# 240 s: runs longer than the 30-strain calibration cost up to ~1.7x less per strain on
# a loaded machine (the packing's fixed cost, other jobs), and 140 s then ended inside the limit.
STRAIN=$(strain_for 240)
echo "calibration: $RATE s per strain; a run of strain $STRAIN (~240 s)"
FAMILY=tl
write_family tl "$STRAIN" 1

# 1. Submitted with a one-minute limit: Slurm kills the task mid-run.
out=$("$DST" make tl.yaml --backend slurm --results res --time 1 2>&1) || fail "submission failed: $out"
echo "$out"
grep -q -- "--time=1\"" "$(manifest_of "$out")" || fail "the manifest lacks --time=1"
job=$(job_of "$out") manifest=$(manifest_of "$out")
run=$(run_of "$manifest" 0)
wait_running "${job}_0" 60 || fail "the task never ran: $(squeue 2>&1)"
started=$SECONDS
wait_gone "$job" 200 || fail "the task outlived its time limit by far: $(squeue 2>&1)"
ran=$((SECONDS - started))
echo "the task ended after $ran s"
wait_released "$run" 30 || fail "the timed-out run is still running 30 s after its job: $(ps -eo pid,args | grep -F "$run")"
claim_released "$run"

# 2. The run is not done: no record, status does not count it, no table row.
[ -f "res/runs/$run/record.json" ] && fail "the run has a record.json: it finished within its time limit (calibration off?) or a killed run was recorded"
status=$("$DST" status tl.yaml --results res --explain 2>&1) && fail "status exits 0 with a timed-out run: $status"
echo "$status"
[ "$(status_row tl)" = "1 0 0 0 1 0" ] || fail "status should count the timed-out run partial, not done: $status"
grep -q "failed task(s) 0;" <<<"$status" || fail "status should name task 0 as failed: $status"
out=$("$DST" make tl.yaml --results res --no-runs 2>&1) || fail "make --no-runs failed: $out"
[ "$(table_state res/tl)" = "0 of 1 runs done (dst make --no-runs)" ] || fail "no partial --no-runs table: $out"
grep -q "^$run," res/tl/table.csv && fail "the --no-runs table includes the timed-out run"
# and it was the time limit that stopped it, the engine keeping its checkpoint
cat "$(dirname "$manifest")/task-0.out"
grep -q "DUE TO TIME LIMIT" "$(dirname "$manifest")/task-0.out" || fail "the task was not killed by its time limit"
[ "$ran" -ge 55 ] || fail "the task ended before its one-minute limit ($ran s)"
grep -q "interrupted by a signal; the checkpoint was written" "res/runs/$run/log.txt" \
  || fail "the engine did not stop cleanly on the limit's SIGTERM: $(tail -5 "res/runs/$run/log.txt")"

# 3. Resubmitted with a longer limit: resumed from its checkpoint, completed.
resubmit_completes tl "$run" 1 400
grep -q "^$run," res/tl/table.csv || fail "the final table lacks the run"
echo "ok: a task killed by its Slurm time limit leaves its run not done; a resubmission completes it"
;;
esac
