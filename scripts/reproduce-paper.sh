#!/usr/bin/env bash
# Installs, builds and runs the main job: the paper's studies at default fidelity, ending in a report.
# Extra arguments go to `creepdem run` (e.g. --fidelity quick, --out DIR, --jobs N).
# Unless given: --out results/paper, and sweep members one per core at a time (--jobs $(nproc), each on one
# thread): on 2 cores that took paper.yaml from 4 min 2-10 s to 2 min 34-56 s (bench/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
given() {  # given OPTION ARGS...: whether ARGS hold OPTION (as "--x v" or "--x=v")
  local option=$1
  shift
  for arg in "$@"; do [[ "$arg" == "$option" || "$arg" == "$option="* ]] && return 0; done
  return 1
}
defaults=()
given --out "$@" || defaults+=(--out results/paper)
given --jobs "$@" || defaults+=(--jobs "$(nproc)")
./build/bin/creepdem run pipelines/paper.yaml "${defaults[@]}" "$@"
