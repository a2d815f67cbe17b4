#!/bin/sh
# The README's entry point on a bare Debian 12 (debootstrap minbase plus git):
# installs make and the toolchain when they are missing, then runs the Makefile
# target of the same name (quick, test, paper, ...). POSIX sh on purpose: bash,
# make and a compiler may all be absent on such a machine.
#   ./dst.sh quick     # small real sweep -> fit -> figures into results-quick/
#   ./dst.sh test      # the test suite
set -eu
cd "$(dirname "$0")"
missing=""
for tool in make g++ cmake bash; do
  command -v "$tool" >/dev/null 2>&1 || missing="$missing $tool"
done
if [ -n "$missing" ]; then
  echo "dst.sh: missing:$missing; installing make, build-essential, cmake (Debian packages)"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends make build-essential cmake bash ca-certificates
fi
[ $# -ge 1 ] || set -- quick
exec make "$@"
