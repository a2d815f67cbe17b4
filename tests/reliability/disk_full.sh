#!/usr/bin/env bash
# A full disk (ulimit -f) or a read-only output folder gives a clear error and a
# non-zero exit, and earlier results in the same folder stay intact.
#   disk_full.sh DST
set -euo pipefail
dst=$1
work=$(mktemp -d)
trap 'chmod -R u+w "$work"; rm -rf "$work"' EXIT
cat > "$work/run.yaml" <<'YAML'
system: {n: 120, lx: 12, seed: 5}
control: {mode: pressure, J: 2.0e-2}
run: {strain: 0.5, settle_strain: 0.1, settle_time: 0, checkpoint_every: 0.1, transient: 0.1}
output: {snapshot_every: 0.1}
YAML
"$dst" run "$work/run.yaml" -o "$work/results/first" -q >/dev/null
before=$(sha256sum "$work/results/first/run.h5" "$work/results/first/summary.json")

# 1. a file-size limit far below the run file's size: writes fail with EFBIG
set +e
( trap '' XFSZ; ulimit -f 40; "$dst" run "$work/run.yaml" --set system.seed=6 -o "$work/results/second" -q ) \
  > "$work/full.out" 2> "$work/full.err"
rc=$?
set -e
[ $rc -ne 0 ] || { echo "FAIL: a full disk was not reported (exit 0)"; exit 1; }
grep -qiE "writing|cannot write|HDF5" "$work/full.err" || { echo "FAIL: unclear message:"; cat "$work/full.err"; exit 1; }
[ ! -f "$work/results/second/run.h5" ] || { echo "FAIL: a partial run.h5 looks complete"; exit 1; }
echo "disk full: exit $rc, $(head -c 200 "$work/full.err" | tr '\n' ' ')"

# 2. a read-only output folder
mkdir -p "$work/results/readonly"
chmod a-w "$work/results/readonly"
if [ "$(id -u)" -eq 0 ]; then
  echo "read-only: skipped (root ignores write permissions)"
else
  set +e
  "$dst" run "$work/run.yaml" -o "$work/results/readonly" -q >/dev/null 2> "$work/ro.err"
  rc=$?
  set -e
  [ $rc -ne 0 ] || { echo "FAIL: a read-only folder was not reported"; exit 1; }
  echo "read-only: exit $rc, $(head -c 200 "$work/ro.err")"
fi

after=$(sha256sum "$work/results/first/run.h5" "$work/results/first/summary.json")
[ "$before" = "$after" ] || { echo "FAIL: earlier results changed"; exit 1; }
echo "ok: earlier results intact"
