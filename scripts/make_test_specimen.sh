#!/usr/bin/env bash
# Makes tests/data/creep_validation_quick_seed1.h5: the quick creep_validation specimen of seed 1 (the state after
# its stages before the loading), written by `creepdem run ... --save-specimen`. The ramp checks of
# tests/test_study_creep_validation.cpp start from it (`--specimen`) instead of from the packing of the build under
# test: the springback of the unseated specimen in the ramp's first second depends on the realisation, and a
# change to the force loop's arithmetic at round-off packs another one (bench/README.md, "ramp_refine").
# Remake it only when the run refuses it: when the preparation's record changed (a stage's parameter, default or
# plugin version; the error names the first line that differs) or the checkpoint format did. Then check that the
# ramp converges on the new one (the test requires 200 ramp steps within 1% of 400 and says so) and write the
# build, date and the test's numbers into tests/data/README.md.
# CREEPDEM=BINARY runs that creepdem (default: build/bin/creepdem). Run from the project root after building.
set -euo pipefail
cd "$(dirname "$0")/.."
CREEPDEM=${CREEPDEM:-./build/bin/creepdem}
[ -x "$CREEPDEM" ] || { echo "no creepdem at '$CREEPDEM' (build first, or set CREEPDEM=BINARY)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# The loading's settings do not enter the specimen; a 30 s hold keeps the run short.
"$CREEPDEM" run pipelines/creep_validation.yaml --fidelity quick --seed 1 --threads 1 --quiet --no-snapshots \
  --no-report --set stages.loading.duration=30s --save-specimen tests/data/creep_validation_quick_seed1.h5 \
  --out "$out/run"
echo "wrote tests/data/creep_validation_quick_seed1.h5 (built by $(git rev-parse --short HEAD))"
