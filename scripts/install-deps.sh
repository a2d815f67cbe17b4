#!/usr/bin/env bash
# Installs the Debian 12 packages dst needs, only those missing. Safe to re-run.
set -euo pipefail
PKGS=(build-essential cmake git pkg-config
      libeigen3-dev libhdf5-dev libgsl-dev libyaml-cpp-dev libceres-dev
      libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libfmt-dev nlohmann-json3-dev
      hdf5-tools python3-matplotlib python3-numpy python3-h5py python3-yaml)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
