#!/usr/bin/env bash
# Installs the Debian packages grains needs to build, test and make figures.
# Idempotent: packages already present are skipped by apt. Run as root (or with sudo).
set -euo pipefail
PKGS=(
  build-essential cmake pkg-config
  libcmocka-dev        # unit-test framework
  libgsl-dev           # fits, statistics, special functions
  libhdf5-dev          # data files
  librandom123-dev     # counter-based random streams (Philox)
  libcjson-dev         # summary.json writing and reading
  zlib1g-dev           # CRC-32 of checkpoints
  gnuplot-nox          # figures
  libcairo2-dev fonts-dejavu-core  # drawing snapshots (grains movie, the report's snapshot figure)
  ffmpeg               # grains movie: H.264 encoding (ffprobe checks it in the tests)
  libopenmpi-dev openmpi-bin  # distributed sweeps (optional at build time)
  clang libclang-rt-dev       # fuzzing (scripts/fuzz.sh: libFuzzer and the sanitizer runtimes)
  python3-numpy python3-h5py  # tests: data.h5 and its H5MD items read back (tests/formats/)
  python3-gsd                 # tests: trajectory.gsd read back with gsd.hoomd
  python3-ase                 # tests: snapshots.xyz read back with ase.io
  python3-mdanalysis          # tests: trajectory.gsd and snapshots.xyz read back with MDAnalysis
  python3-matplotlib python3-pytest  # the Python package python/grains and its tests (python/README.md)
  python3-venv python3-setuptools python3-wheel  # pip install of python/ into a venv, offline (tests/install)
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
