#!/usr/bin/env bash
# Installs the Debian 12 packages creepdem needs to build, test and write reports.
# Idempotent: does nothing when every package is already installed. Runs as root (or via sudo).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libyaml-cpp-dev libfmt-dev libcli11-dev
  libhdf5-dev hdf5-tools
  libboost-test-dev
  nlohmann-json3-dev
  libopenmpi-dev openmpi-bin
  gnuplot-nox
  clang-14 libclang-rt-14-dev libomp-14-dev  # libFuzzer harnesses (scripts/fuzz.sh, test fuzz_readers)
  libsuitesparse-dev libopenblas-dev  # CHOLMOD for the quasi-static solver; OpenBLAS makes it 6x faster
  libhypre-dev  # BoomerAMG: the quasi-static solver's multigrid preconditioner on large (full-fidelity) specimens
)
# Optional extras: set CREEPDEM_EXTRA_PACKAGES="lammps" etc. to add more (used by bench/).
if [ -n "${CREEPDEM_EXTRA_PACKAGES:-}" ]; then
  read -r -a extra <<<"$CREEPDEM_EXTRA_PACKAGES"
  packages+=("${extra[@]}")
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
