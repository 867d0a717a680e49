#!/usr/bin/env bash
# Makes datasets/discrepancy_measured.csv: SYNTHETIC "laboratory" creep curves for pipelines/discrepancy.yaml.
#
# No measured creep curve of the paper's mixture is published (only two creep rates), so the loop is exercised
# on curves whose fault is known and is the only fault: the loop's own base specimen (quick fidelity, seed 1)
# at 40 C, 0.4 / 0.6 / 0.8 MPa for 3 h, with its strain multiplied
# by FACTOR (a packing effect the Eq. 1 / Eq. 2 conversion misses: the true mixture is that much more
# compliant) and Gaussian noise of NOISE_ABS + NOISE_REL x strain (an LVDT on a specimen), sampled every 60 s
# (every row of the 10 s loading ramp). No recovery: when these curves were made the base DEM's recovery at a
# 1% seating stress was not reliable (the seed-1 specimen's strain jumping by -1e-3 in one step after
# unloading at 0.4 and 0.6 MPa; fixed since, tests/test_recovery_unloading.cpp), and the committed curves are
# kept as they were.
# EFFECT=damage makes datasets/discrepancy_damage_measured.csv (pipelines/discrepancy_damage.yaml) likewise
# with damaging contacts (burgers_damage, damage_rate A_HIDDEN = 6e-5 1/s).
# EFFECT=stress makes datasets/discrepancy_stress_measured.csv instead (pipelines/discrepancy_stress.yaml): the
# same specimen with Norton dashpots (burgers_powerlaw, exponent N_HIDDEN = 2 for both dashpots) in its mortar
# contacts and no factor, i.e. a compliance that grows with the load. Their reference force is the loop's own
# rule, F_ref = sigma_ref L^2 (sigma_ref: geometric mean of the three loads, L = 2.5 mm the quick specimen's
# mortar spheres), so that the exponent is the one hidden quantity.
# TARGET=FILE writes there instead of datasets/ (tests/test_discrepancy_loop.cpp makes the curves afresh with the
# build under test, so that what the loop must find is the planted effect alone, on whatever realisation of the
# specimen that build packs); CREEPDEM=BINARY runs that creepdem (default: build/bin/creepdem).
# Run from the project root after building: bash scripts/make_discrepancy_dataset.sh
set -euo pipefail
cd "$(dirname "$0")/.."
CREEPDEM=${CREEPDEM:-./build/bin/creepdem}
[ -x "$CREEPDEM" ] || { echo "no creepdem at '$CREEPDEM' (build first, or set CREEPDEM=BINARY)" >&2; exit 2; }
EFFECT=${EFFECT:-scaling}
N_HIDDEN=${N_HIDDEN:-2}
A_HIDDEN=${A_HIDDEN:-6e-5}
# The reference force of the Burger's extensions: the loop's rule sigma_ref L^2 for the three loads, L = 2.5 mm.
f_ref=$(python3 -c "print(repr((0.4e6 * 0.6e6 * 0.8e6) ** (1 / 3) * 2.5e-3 ** 2))")
# Both mortar contact pairs on the Burger's extension $1 with its own parameters $2.
extension() {
  extra=(--set "stages.contact_assignment.mortar_mortar_model=$1"
         --set "stages.contact_assignment.aggregate_mortar_model=$1"
         --set "stages.contact_assignment.mortar_mortar_params=$2"
         --set "stages.contact_assignment.aggregate_mortar_params=$2")
}
if [ "$EFFECT" = stress ]; then
  FACTOR=${FACTOR:-1}
  target=datasets/discrepancy_stress_measured.csv
  extension burgers_powerlaw "F_ref=$f_ref, n_m=$N_HIDDEN, n_k=$N_HIDDEN"
elif [ "$EFFECT" = damage ]; then
  # Tertiary creep: burgers_damage (Kachanov, exponent r = 2) with damage_rate A_HIDDEN and the same reference
  # force. A = 6e-5 1/s accelerates the last hour; 1.2e-4 ruptures the specimen before 3 h (seen).
  FACTOR=${FACTOR:-1}
  target=datasets/discrepancy_damage_measured.csv
  extension burgers_damage "F_ref=$f_ref, damage_rate=$A_HIDDEN, r=2"
elif [ "$EFFECT" = scaling ]; then
  FACTOR=${FACTOR:-1.6}
  target=datasets/discrepancy_measured.csv
  extra=()
else
  echo "EFFECT must be scaling, stress or damage, not '$EFFECT'" >&2
  exit 2
fi
# SEED=2 makes the curves of another aggregate arrangement instead: then the measured shape differs from the
# base DEM's as well (the specimen-to-specimen spread, ~20%), and the diagnosis, which has no cause for that,
# names a flexible macro model (viscoplastic_flow, seen) rather than the scaling.
SEED=${SEED:-1}
NOISE_ABS=${NOISE_ABS:-3e-6}
NOISE_REL=${NOISE_REL:-0.003}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for s in 0.4 0.6 0.8; do
  name="c${s/./}"  # c04, c06, c08
  "$CREEPDEM" run pipelines/creep_validation.yaml --fidelity quick --seed "$SEED" --threads 1 --quiet --no-report \
    --set "stages.loading.stress=$s MPa" --set stages.loading.ramp_time=10s --set stages.loading.duration=10790s \
    --set "stages.loading.curve=$name" "${extra[@]}" --out "$out/$name" >/dev/null
done
python3 - "$out" "$FACTOR" "$NOISE_ABS" "$NOISE_REL" > "$out/measured.csv" <<'PY'
import csv, random, sys
out, factor, noise_abs, noise_rel = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
rng = random.Random(20261218)
print("curve,time_s,stress_mpa,temperature_c,strain")
for name in ("c04", "c06", "c08"):
    rows = list(csv.DictReader(open(f"{out}/{name}/curves.csv")))
    next_t = 0.0
    for r in rows:
        t, stress = float(r["time_s"]), float(r["stress_mpa"])
        # Every row of the loading ramp (the test's conditions are read from it), else one every 60 s.
        ramp = t <= 10.0 + 1e-9
        if t + 1e-9 < next_t and not ramp:
            continue
        next_t = t + 60.0
        e = factor * float(r["strain"])
        e += rng.gauss(0.0, noise_abs + noise_rel * abs(e))
        print(f"{name},{t:g},{float(r['stress_mpa']):g},{float(r['temperature_c']):g},{e:.6e}")
PY
target=${TARGET:-$target}
mv "$out/measured.csv" "$target"
echo "wrote $target ($EFFECT, seed $SEED, factor $FACTOR, noise $NOISE_ABS + $NOISE_REL x strain)"
