#!/usr/bin/env bash
# A full disk (ulimit -f) or a read-only output folder gives a clear error and a
# non-zero exit, and earlier results in the same folder stay intact. As root the
# read-only case runs as the user nobody (root ignores permission bits); exits 77
# (ctest: skipped) only where that is impossible, after the other checks pass.
#   disk_full.sh DST
set -euo pipefail
dst=$1
work=$(mktemp -d)
trap 'chmod -R u+w "$work"; rm -rf "$work"' EXIT
cat > "$work/run.yaml" <<'YAML'
system: {n: 120, lx: 12, seed: 5}
control: {mode: pressure, J: 2.0e-2}
run: {strain: 0.5, settle_strain: 0.1, settle_time: 0, undrained_settle_time: 0, checkpoint_every: 0.1, transient: 0.1}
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
[ ! -f "$work/results/second/end_state.h5" ] || { echo "FAIL: an end state of a run that wrote no run.h5"; exit 1; }
echo "disk full: exit $rc, $(head -c 200 "$work/full.err" | tr '\n' ' ')"

# 2. a read-only output folder (chmod 555) holding earlier results. Root ignores
# permission bits, so as root (CI) the run is started as the unprivileged user
# nobody (setpriv or runuser, util-linux); the temp folder, the run file and the
# binary must then be reachable by nobody (the binary is copied here if not).
ro=$work/results/readonly
mkdir -p "$ro/earlier"
cp "$work/results/first/summary.json" "$ro/earlier/summary.json"
echo "notes kept from an earlier session" > "$ro/notes.txt"
contents() { (cd "$1" && find . -printf '%p %s\n' | sort && find . -type f -exec sha256sum {} + | sort); }
ro_before=$(contents "$ro")
chmod 555 "$ro"
ro_skip=""
as_user=()
ro_dst=$dst
if [ "$(id -u)" -eq 0 ]; then
  if ! id nobody >/dev/null 2>&1; then
    ro_skip="no user nobody to run as"
  elif command -v setpriv >/dev/null 2>&1; then
    as_user=(setpriv --reuid="$(id -u nobody)" --regid="$(id -g nobody)" --clear-groups)
  elif command -v runuser >/dev/null 2>&1 || [ -x /usr/sbin/runuser ]; then
    as_user=("$(command -v runuser || echo /usr/sbin/runuser)" -u nobody --)
  else
    ro_skip="neither setpriv nor runuser (util-linux) is installed"
  fi
  if [ -z "$ro_skip" ]; then
    chmod 755 "$work" "$work/results"   # mktemp -d makes $work 0700
    if ! "${as_user[@]}" test -r "$work/run.yaml"; then
      ro_skip="nobody cannot read $work/run.yaml (a parent folder of $work is closed?)"
    elif ! "${as_user[@]}" "$ro_dst" --help >/dev/null 2>&1; then
      # The binary's folder may be closed to others (a build under a 0700 home):
      # a copy in the temp folder is reachable.
      cp "$dst" "$work/dst" && chmod 755 "$work/dst" && ro_dst=$work/dst
      echo "read-only: nobody cannot execute $dst; using a copy in $work"
      if ! "${as_user[@]}" "$ro_dst" --help >/dev/null 2>&1; then
        ro_skip="nobody cannot execute $dst nor a copy in $work (noexec /tmp?)"
      fi
    fi
    if [ -z "$ro_skip" ] && "${as_user[@]}" touch "$ro/.probe" 2>/dev/null; then
      rm -f "$ro/.probe"
      ro_skip="nobody can write into a chmod 555 folder (a filesystem without permissions?)"
    fi
  fi
fi
if [ -n "$ro_skip" ]; then
  echo "read-only: cannot test as root: $ro_skip"
else
  set +e
  "${as_user[@]}" "$ro_dst" run "$work/run.yaml" --set system.seed=7 -o "$ro" -q >/dev/null 2> "$work/ro.err"
  rc=$?
  set -e
  [ $rc -ne 0 ] || { echo "FAIL: a read-only folder was not reported (exit 0)"; exit 1; }
  grep -qF "$ro" "$work/ro.err" && grep -qiE "permission denied|read-only|cannot (write|create)" "$work/ro.err" \
    || { echo "FAIL: unclear message for a read-only folder (exit $rc):"; cat "$work/ro.err"; exit 1; }
  ro_after=$(contents "$ro")
  [ "$ro_before" = "$ro_after" ] || {
    echo "FAIL: the read-only folder's earlier contents changed:"; diff <(echo "$ro_before") <(echo "$ro_after"); exit 1; }
  echo "read-only${as_user:+ (as nobody)}: exit $rc, $(head -c 200 "$work/ro.err" | tr '\n' ' ')"
  echo "ok: the read-only folder's earlier contents are unchanged"
fi

after=$(sha256sum "$work/results/first/run.h5" "$work/results/first/summary.json")
[ "$before" = "$after" ] || { echo "FAIL: earlier results changed"; exit 1; }
echo "ok: earlier results intact"
if [ -n "$ro_skip" ]; then
  echo "SKIP: the read-only folder was not tested: $ro_skip"
  exit 77
fi
