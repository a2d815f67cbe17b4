#!/usr/bin/env bash
# Committed results can never drift from the code: re-run a few committed cheap
# (high-J, no warm start) runs from the resolved configuration stored in their
# records and check the new summaries agree with the committed ones within their
# errors (3 sigma of the combined standard errors). Records of this build's physics
# version only: while a version change is being computed the old version's records
# are kept beside the new ones (docs/workflows.md), and no code can reproduce them.
#   regenerate.sh DST RESULTS_DIR [COUNT]
set -euo pipefail
dst=$1
results=$2
count=${3:-2}
version=$("$dst" --version | sed -n 's/.*(physics version \([0-9]*\)).*/\1/p')
[ -n "$version" ] || { echo "FAIL: no physics version in: $("$dst" --version)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mapfile -t picks < <(python3 - "$results" "$count" "$version" <<'PY'
import glob, json, os, sys
results, count, version = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
cands = []
records = [(p, json.load(open(p))) for p in sorted(glob.glob(os.path.join(results, "runs", "*", "record.json")))]
for path, r in records:
    if r.get("physics_version") != version:
        continue
    s = r.get("summary", {})
    if r.get("warm_start_from") or s.get("termination") not in ("completed", "target_error_reached"):
        continue
    if "mode: pressure" in r["resolved_yaml"] and s.get("J", 0) >= 0.03:
        cands.append((s.get("steps", 0), path))
for _, path in sorted(cands)[:count]:
    print(path)
PY
)
if [ ${#picks[@]} -eq 0 ]; then
  echo "SKIP: no committed cheap run records of physics version $version under $results/runs"
  exit 77
fi
fail=0
for rec in "${picks[@]}"; do
  id=$(basename "$(dirname "$rec")")
  python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['resolved_yaml'], end='')" "$rec" > "$work/$id.yaml"
  "$dst" run "$work/$id.yaml" -o "$work/$id" -q >/dev/null
  python3 - "$rec" "$work/$id/summary.json" <<'PY' || fail=1
import json, math, sys
old = json.load(open(sys.argv[1]))["summary"]
new = json.load(open(sys.argv[2]))
bad = []
for k in ("phi", "eta", "mu", "chi_f", "z", "pressure"):
    a, b = old[k], new[k]
    tol = 3 * math.hypot(old[k + "_err"], new[k + "_err"]) + 1e-12 * max(1, abs(a))
    status = "ok" if abs(a - b) <= tol else "DRIFT"
    if status != "ok":
        bad.append(k)
    print(f"  {k:9s} committed {a:.6g} ± {old[k + '_err']:.2g}  now {b:.6g} ± {new[k + '_err']:.2g}  {status}")
print(("FAIL " if bad else "ok   ") + sys.argv[1])
sys.exit(1 if bad else 0)
PY
done
exit $fail
