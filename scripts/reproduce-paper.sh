#!/usr/bin/env bash
# Installs, builds and runs the main job: the paper's studies at default fidelity, ending in a report.
# Extra arguments go to `creepdem run` (e.g. --fidelity quick, --out DIR, --jobs N).
# Sweep members run one per core at a time (--jobs $(nproc), each on one thread) unless --jobs is given:
# on 2 cores that took paper.yaml from 4 min 2-10 s to 2 min 34-56 s (bench/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
jobs=(--jobs "$(nproc)")
for arg in "$@"; do
  [[ "$arg" == --jobs || "$arg" == --jobs=* ]] && jobs=()
done
./build/bin/creepdem run pipelines/paper.yaml --out results/paper "${jobs[@]}" "$@"
