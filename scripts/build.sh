#!/usr/bin/env bash
# Installs what is missing (Debian 12 packages), configures and builds creepdem into ./build.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
