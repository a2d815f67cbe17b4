#!/usr/bin/env bash
# `dst make --backend slurm` and `dst status` against a real one-machine Slurm
# started here (munged, slurmctld, slurmd as root, private ports, sockets and
# state under a temp dir). Exits 77 (ctest: skipped) where Slurm or munge is not
# installed or we are not root; installs nothing itself.
# Usage: slurm_test.sh DST_BINARY SOURCE_DIR
set -uo pipefail
DST=$1 SRC=$2
SKIP=77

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
  sleep 1
  rm -rf "$WORK"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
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
status=$(wait_for_job)
grep -q "FAILED" <<<"$status" || fail "the blown-up task should show as failed: $status"
grep -q "quick_references             4     2" <<<"$status" || fail "references should have 2 done: $status"

# 2. Resubmit: only the two failed runs go out again.
out=$("$DST" make "$WF" --backend slurm --results res $FAMILIES 2>&1) || fail "resubmission failed: $out"
echo "$out"
grep -q "2 run(s)" <<<"$out" || fail "expected only the 2 failed runs resubmitted"
status=$(wait_for_job)
grep -q "FAILED" <<<"$status" && fail "still failing: $status"

# 3. Everything is done: another make submits nothing and writes the tables.
out=$("$DST" make "$WF" --backend slurm --results res $FAMILIES 2>&1) || fail "final make failed: $out"
grep -q "all 44 run(s) up to date" <<<"$out" || fail "expected nothing to do: $out"
for t in quick_const_phi quick_binary quick_clm_pd quick_clm_gd quick_d_family quick_references; do
  [ -s "res/$t/table.csv" ] || fail "no table for $t"
done
echo "ok: slurm backend"
