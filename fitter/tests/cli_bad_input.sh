#!/usr/bin/env bash
# Bad input: exit code 2 and a "file:line:col: column: message" error; a
# combination that cannot be determined: exit 1 with null values, never a number.
set -u
dst="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

expect() {  # expect CODE MESSAGE -- command...
  local code="$1" message="$2"; shift 3
  "$@" > out.txt 2> err.txt
  local rc=$?
  [ "$rc" -eq "$code" ] || fail "$*: exit $rc, expected $code; stderr: $(cat err.txt)"
  grep -qF -- "$message" err.txt || fail "$*: stderr lacks '$message': $(cat err.txt)"
}

printf 'group,chi_f,eta\n0,0,1\n' > TABLE.csv
expect 2 "TABLE.csv:1:1: column 'phi': missing" -- "$dst" fit binary TABLE.csv -o F.json
[ -e F.json ] && fail "F.json written for a rejected table"

printf 'group,chi_f,phi,eta\n0,0,0.7,10\n0,0,0.71,nan\n' > nan.csv
expect 2 "nan.csv:3:10: column 'eta': 'nan' is not a finite number" -- "$dst" fit binary nan.csv -o F.json

printf 'group,chi_f,phi,eta\n0,0,0.7,-4\n' > neg.csv
expect 2 "neg.csv:2:9: column 'eta': -4 must be > 0" -- "$dst" fit binary neg.csv -o F.json

expect 2 "missing.csv:1:1: file: cannot open" -- "$dst" fit binary missing.csv -o F.json

# Numbers follow the run loader's rules (sweep/src/yaml_scalar.cpp): no hex, no
# blanks around the digits; a subnormal is a valid number.
printf 'group,chi_f,phi,eta\n0,0,0.7,0x1p3\n' > hex.csv
expect 2 "hex.csv:2:9: column 'eta': '0x1p3' is not a number" -- "$dst" fit binary hex.csv -o F.json
printf 'group,chi_f,phi,eta\n0,0,0.7, 1.0\n' > padded.csv
expect 2 "padded.csv:2:10: column 'eta': '1.0' has blanks around it" -- "$dst" fit binary padded.csv -o F.json
[ -e F.json ] && fail "F.json written for a rejected table"
"$dst" fit synth-binary S.csv --seed 2 > /dev/null 2>&1 || fail "synth"
awk -F, 'BEGIN { OFS = "," } NR == 3 { $5 = "4.9e-324" } { print }' S.csv > subnormal.csv
"$dst" fit binary subnormal.csv -o SUB.json > /dev/null 2> err.txt || fail "a subnormal eta_err was refused: $(cat err.txt)"

printf 'J,chi_f,phi,eta\n1e-3,0.5,0.8,100\n' > clm.csv
expect 2 "clm.csv:1:1: column 'fcl': missing" -- "$dst" fit clm clm.csv -o F.json

# One group only: group fit determined, combination not: exit 1, values null.
"$dst" fit synth-binary T.csv --seed 2 || fail "synth"
awk -F, 'NR <= 2 || $1 == "0.4"' T.csv > one.csv
expect 1 "combination fit not determined" -- "$dst" fit binary one.csv -o ONE.json
grep -q '"method": "none"' ONE.json || fail "one group: method"
tr -d ' \n' < ONE.json | grep -q '"phic_f":{"determined":false,"err":null,"value":null}' || fail "one group: phic_f not null"

# A binary FIT.json lacks the CLM laws: predict refuses with the key name.
"$dst" fit binary T.csv -o B.json 2>/dev/null || fail "fit"
expect 2 "B.json: key 'phi_model.kprime_f': missing" -- "$dst" predict B.json --alpha 1 -o C.csv
expect 2 "--alpha: required by --protocol d_family" -- "$dst" predict B.json -o C.csv
expect 2 "--samples: 1 must be 0 (no bands) or at least 2" -- "$dst" predict B.json --alpha 1 --samples 1 -o C.csv
# NaN parameters and unbounded sizes are refused before anything is computed.
expect 2 "--alpha: nan is not a number" -- "$dst" predict B.json --alpha nan -o C.csv
expect 2 "--alpha: inf must be finite" -- "$dst" predict B.json --alpha inf -o C.csv
expect 2 "--fcl: nan is not a number" -- "$dst" predict B.json --protocol const_fcl_pd --fcl nan -o C.csv
expect 2 "--J0: nan must be finite and > 0" -- "$dst" predict B.json --alpha 1 --J0 nan -o C.csv
expect 2 "--J-max: inf must be finite" -- "$dst" predict B.json --alpha 1 --J-max inf -o C.csv
expect 2 "--points: 2000000000 must be in [2, 100000]" -- "$dst" predict B.json --alpha 1 --points 2000000000 -o C.csv
expect 2 "--points: 1 must be in [2, 100000]" -- "$dst" predict B.json --alpha 1 --points 1 -o C.csv
expect 2 "--samples: 1000000 must be at most 100000" -- "$dst" predict B.json --alpha 1 --samples 1000000 -o C.csv
[ -e C.csv ] && fail "C.csv written for rejected options"
echo "ok"
