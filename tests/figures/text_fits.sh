#!/usr/bin/env bash
# Every figure drawn from the committed results (the paper figures and the accuracy
# charts) renders, is non-empty, and keeps all its text inside the canvas
# (DST_FIGURE_STRICT=1 makes dstfig.check_text_fits an error). Nothing is written
# into results/: the figures go to a temporary folder.
#   text_fits.sh PYTHON SOURCE_DIR
set -euo pipefail
python=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export DST_FIGURE_STRICT=1
cd "$src"
"$python" scripts/figures/paper.py --results results --output "$work/paper"
# An accuracy workflow's figure target: its script and the tables of its families,
# read from the workflow file as dst make would pass them.
chart() {
  local workflow=$1 script=$2 out=$3
  local inputs=()
  for table in $("$python" - "$workflow" <<'PY'
import sys, yaml
targets = yaml.safe_load(open(sys.argv[1]))["targets"]
for name, t in targets.items():
    if "figure" in t:
        for i in t["inputs"]:
            print(f"results/{i}/table.csv")
PY
  ); do
    [ -f "$table" ] && inputs+=(--input "$table")
  done
  "$python" "$script" --results results --output "$work/$out" "${inputs[@]}"
}
chart workflows/accuracy.yaml scripts/figures/accuracy.py accuracy
chart workflows/accuracy_rkc.yaml scripts/figures/accuracy_rkc.py accuracy_rkc
chart workflows/accuracy_rkc_high.yaml scripts/figures/accuracy_rkc.py accuracy_rkc_high
chart workflows/accuracy_rkc_low.yaml scripts/figures/accuracy_rkc.py accuracy_rkc_low
empty=$(find "$work" -name '*.png' -size -2k)
[ -z "$empty" ] || { echo "FAIL: empty figures: $empty"; exit 1; }
n=$(find "$work" -name '*.png' | wc -l)
[ "$n" -ge 15 ] || { echo "FAIL: only $n figures rendered"; exit 1; }
echo "ok: $n figures rendered, every text inside its canvas"
