#!/usr/bin/env bash
# Configures and builds ofbtune (Release) into ./build. Executables land in build/bin/.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j2 >> build.log 2>&1 || { tail -60 build.log; exit 1; }
echo "build: ok (build/bin: $(ls build/bin | tr '\n' ' '))"
