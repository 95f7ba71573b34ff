#!/usr/bin/env bash
# The README's test command: installs dependencies, builds, runs every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
# With Open MPI installed the MPI test (tests/mpi, in ctest when ofbtune-mpi is built) must run.
if command -v mpirun > /dev/null && [ ! -x build/bin/ofbtune-mpi ]; then
  echo "test: mpirun is installed but ofbtune-mpi was not built (see build.log: find_package(MPI)); the MPI test would not run" >&2
  exit 1
fi
cd build
ctest --output-on-failure -j2 --timeout 900
