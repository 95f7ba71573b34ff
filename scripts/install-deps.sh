#!/usr/bin/env bash
# Installs every Debian package the build, the tests, the plots, the Python module and ofbtune-mpi
# (Open MPI) need. Idempotent.
set -euo pipefail
# Sanitizers and fuzzing (scripts/sanitize.sh, scripts/fuzz.sh): gcc's runtimes libasan8, libubsan1,
# libtsan2 come with build-essential (libgcc-12-dev); clang-14 + libclang-rt-14-dev hold libFuzzer
# (libclang_rt.fuzzer-x86_64.a) and clang's sanitizer runtimes; ccache keeps every rebuild cheap (build.sh,
# sanitize.sh and fuzz.sh compile through it when it is installed).
packages=(build-essential cmake pkg-config libeigen3-dev libnlopt-cxx-dev coinor-libipopt-dev
          libsundials-dev liborocos-kdl-dev liburdfdom-dev catch2 libtomlplusplus-dev nlohmann-json3-dev libcli11-dev gnuplot-nox
          pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
          clang clang-14 libclang-rt-14-dev ccache libopenmpi-dev openmpi-bin)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
