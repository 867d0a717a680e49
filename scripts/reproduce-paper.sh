#!/usr/bin/env bash
# Installs, builds and runs the main job: the paper's studies at default fidelity, ending in a report.
# Extra arguments go to `creepdem run` (e.g. --fidelity quick, --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/bin/creepdem run pipelines/paper.yaml --out results/paper "$@"
