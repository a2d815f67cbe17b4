#!/usr/bin/env bash
# Side-by-side speed of dst and LAMMPS on the same kind of dense frictional scene,
# measured in one run, interleaved (A B A B), medians reported.
#   bench/lammps_side_by_side.sh [ANCHOR_DIR] [REPEATS]
# ANCHOR_DIR holds in.setup and in.bench (default ../shared/anchors/lammps); they
# are run from a scratch folder and never copied into the project.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
anchor=$(cd "${1:-$here/../shared/anchors/lammps}" && pwd)
repeats=${2:-3}
dst=${DST:-$here/build/dst}
steps=${LAMMPS_STEPS:-20000}
command -v lmp >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cd "$scratch"
echo "preparing the LAMMPS scene (in.setup, ~2 min)..." >&2
lmp -in "$anchor/in.setup" -log setup.log >/dev/null
lammps_ns=()
dst_ns=()
for r in $(seq "$repeats"); do
  # LAMMPS on one core: Loop time / (steps * particles)
  OMP_NUM_THREADS=1 lmp -in "$anchor/in.bench" -var nsteps "$steps" -log bench.log >/dev/null
  loop=$(awk '/^Loop time of/{print $4}' bench.log | tail -1)
  natoms=$(awk '/^Loop time of/{print $(NF-1)}' bench.log | tail -1)
  lammps_ns+=("$(python3 -c "print($loop*1e9/($steps*$natoms))")")
  "$dst" bench --json --sizes 948 --repeats 1 > dst_bench.json
  dst_ns+=("$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["ns_per_particle_step"])' dst_bench.json)")
done
# rkc against dst's own Euler, per unit strain, measured in one dst run (J = 1e-3, 1e-4)
"$dst" bench --json --sizes 948 --repeats 1 --per-strain > dst_per_strain.json
python3 - "$steps" dst_bench.json "${lammps_ns[@]}" -- "${dst_ns[@]}" <<'PY'
import json, statistics, sys
bench = json.load(open(sys.argv[2]))
per_strain = json.load(open("dst_per_strain.json"))
args = sys.argv[3:]
cut = args.index("--")
lammps = [float(x) for x in args[:cut]]
dst = [float(x) for x in args[cut + 1:]]
lm, dm = statistics.median(lammps), statistics.median(dst)
# Steps per unit strain at the same stiffness ratio S = k_n/(zeta_mean gammadot d):
# LAMMPS (inertial, kept overdamped with m k_n/zeta^2 = 0.01, in.bench) takes
# dt = 0.002 zeta/k_n, i.e. 500 S steps; dst's explicit overdamped Euler takes
# dt = f zeta_min/k_n with zeta_min = (1 - polydispersity) zeta_mean, i.e.
# S/(f (1 - polydispersity)) steps.
f, poly = bench["dt_factor"], bench["polydispersity"]
lammps_steps, dst_steps = 1.0 / 0.002, 1.0 / (f * (1.0 - poly))
per_strain_steps_ratio = lammps_steps / dst_steps
print(f"LAMMPS ns/particle/step: {lm:.1f} (runs {', '.join(f'{x:.1f}' for x in lammps)})")
print(f"dst    ns/particle/step: {dm:.1f} (runs {', '.join(f'{x:.1f}' for x in dst)})")
print(f"per step: dst is {lm/dm:.1f}x faster")
print(f"steps per unit strain at equal stiffness: LAMMPS {lammps_steps:.0f} S, dst {dst_steps:.1f} S "
      f"(dt_factor {f}): {per_strain_steps_ratio:.0f}x fewer")
print(f"per unit strain at equal stiffness: dst is {lm/dm*per_strain_steps_ratio:.0f}x faster (explicit Euler)")
for J in ("1e-3", "1e-4"):
    rkc = per_strain.get(f"rkc_speedup_per_strain_J{J}")
    if rkc:
        print(f"  with run.integrator: rkc (s = {per_strain.get('rkc_charted_stages', 16)}) at J = {J}: {rkc:.1f}x less CPU per strain than dst's Euler, "
              f"so {lm/dm*per_strain_steps_ratio*rkc:.0f}x faster than LAMMPS per unit strain")
PY
