#!/usr/bin/env bash
# End to end: synthetic binary and CLM tables -> dst fit binary -> dst fit clm
# --binary -> dst predict, checking exit codes, FIT.json keys and CSV columns.
set -u
dst="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$dst" fit synth-binary T.csv --seed 3 || fail "synth-binary exit $?"
"$dst" fit binary T.csv -o FIT.json 2>err.txt || fail "fit binary exit $?: $(cat err.txt)"
for key in phic_f phic_nf b_phic k_f k_nf b_k m_f m_nf b_m groups two_stage joint method solver \
           reduced_chi2 input_hash schema schema_version command_line termination iterations; do
  grep -q "\"$key\"" FIT.json || fail "FIT.json lacks key $key"
done
grep -q '"schema": "dst.fit"' FIT.json || fail "schema"
grep -q '"method": "joint"' FIT.json || fail "method is not joint"
grep -q '"termination": "CONVERGENCE"' FIT.json || fail "no CONVERGENCE"
# The recorded hash is FNV-1a 64 of the bytes: 16 hex digits.
grep -Eq '"input_hash": "[0-9a-f]{16}"' FIT.json || fail "input_hash format"

"$dst" fit binary T.csv -o FIT_huber.json --loss huber 2>err.txt || fail "--loss huber exit $?: $(cat err.txt)"
grep -q '"name": "huber"' FIT_huber.json || fail "loss not recorded"

# Sweep format: frictional_fraction groups, units comment, extra and _err columns.
{
  echo "# units: phi [-], eta [eta0]"
  echo "frictional_fraction,J,chi_f,chi_f_err,phi,phi_err,eta,eta_err,mu"
  tail -n +3 T.csv | awk -F, '{print $1",1e-3,"$2",0.01,"$3",0.001,"$4","$5",0.3"}'
} > sweep.csv
"$dst" fit binary sweep.csv -o FIT_sweep.json 2>err.txt || fail "sweep table exit $?: $(cat err.txt)"
grep -q '"group_column": "frictional_fraction"' FIT_sweep.json || fail "sweep grouping"

"$dst" fit synth-clm C.csv --seed 4 || fail "synth-clm"
"$dst" fit clm C.csv --binary FIT.json -o FIT_CLM.json 2>err.txt || fail "fit clm exit $?: $(cat err.txt)"
for key in chi_f_model phi_model binary phic_f k_f m_f b_m kprime_f; do
  grep -q "\"$key\"" FIT_CLM.json || fail "FIT_CLM.json lacks key $key"
done

"$dst" fit clm C.csv --binary FIT.json --fit-phi-exponent -o FIT_E.json 2>err.txt || fail "--fit-phi-exponent: $(cat err.txt)"
grep -q '"exponent_fitted": true' FIT_E.json || fail "exponent not fitted"

"$dst" predict FIT_CLM.json --protocol d_family --D 1 --J0 1e-3 --alpha -2,-1.5,-0.5,0.5,1 -o CURVES.csv \
  || fail "predict d_family exit $?"
head -1 CURVES.csv | grep -q '^alpha,J,fcl,chi_f,phi,eta,' || fail "CURVES.csv header: $(head -1 CURVES.csv)"
[ "$(wc -l < CURVES.csv)" -eq 1001 ] || fail "expected 5 x 200 rows"
grep -q '"schema": "dst.curves"' CURVES.csv.json || fail "sidecar"
# Prediction bands (default 200 drawn models): the columns exist, bracket the
# curve, and the sidecar says what was drawn (phic, k, m together).
head -1 CURVES.csv | grep -q ',chi_f_lo,chi_f_hi,phi_lo,phi_hi,eta_lo,eta_hi,ln_eta_err$' || fail "band columns: $(head -1 CURVES.csv)"
awk -F, 'NR > 1 && $12 == 1 && ($17 > $6 * (1 + 1e-12) || $18 < $6 * (1 - 1e-12) || !($19 > 0)) {bad=1} END {exit bad}' CURVES.csv \
  || fail "eta_lo <= eta <= eta_hi and ln_eta_err > 0 on valid points"
grep -q '"laws.phic, laws.k, laws.m (together, laws.covariance)"' CURVES.csv.json || fail "sidecar: laws not drawn together"
grep -q '"covariance"' FIT_CLM.json || fail "FIT_CLM.json: no covariance"
"$dst" predict FIT_CLM.json --protocol d_family --alpha 1 --points 5 --samples 0 -o NOBAND.csv || fail "--samples 0"
awk -F, 'NR > 1 && $19 != "nan" {bad=1} END {exit bad}' NOBAND.csv || fail "--samples 0 must leave the bands NaN"
"$dst" predict FIT_CLM.json --protocol d_family --alpha 1 --points 5 --seed 7 -o S1.csv && \
  "$dst" predict FIT_CLM.json --protocol d_family --alpha 1 --points 5 --seed 7 -o S2.csv && cmp -s S1.csv S2.csv \
  || fail "one seed must give the same bands"
"$dst" predict FIT_CLM.json --protocol const_fcl_gd --fcl-gd 100,300,1000 -o GD.csv || fail "predict gd"
head -1 GD.csv | grep -q '^fcl_gd,J,fcl,chi_f,phi,eta,' || fail "GD.csv header"
grep -q '"phi_turning"' GD.csv.json || fail "no cusp at high fcl_gd"
"$dst" predict FIT_CLM.json --protocol const_fcl_pd --fcl 0.1,1 --points 20 -o PD.csv || fail "predict pd"

"$dst" predict FIT_CLM.json --protocol d_family --D inf --alpha 1 --points 20 -o INF.csv || fail "predict D=inf"
awk -F, 'NR > 1 && $4 != 0 {bad=1} END {exit bad}' INF.csv || fail "D=inf must give chi_f = 0"

"$dst" predict FIT_CLM.json --protocol d_family --D 0 --alpha 1 --points 20 -o ZERO.csv || fail "predict D=0"
awk -F, 'NR > 1 && $4 != 1 {bad=1} END {exit bad}' ZERO.csv || fail "D=0 must give chi_f = 1"
echo "ok"
