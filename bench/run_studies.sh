#!/bin/bash
# Wall times of the studies on this machine, as a Markdown section for bench/README.md: creep_validation
# quasi-static at quick and default fidelity on 1 and 2 threads, explicit (mass-scaled) at quick on 1 thread (the
# default fixed 0.5 s hold steps, and the converged settings: growing hold steps, dt_growth 3e-5, and a ramp of
# 50,000 steps; one run, ~100 s) and the same two at default fidelity on 2 threads (one run each, ~17 min: there
# the growing steps converge at dt_growth 1e-5; at 3e-5 the inertia guard warns and the curve dips 1.14%), with
# their strain against the quasi-static curve, and pipelines/paper.yaml at default with and without --jobs.
# With --full, creep_validation at full fidelity (the paper's 40 x 40 x 80 mm specimen, quasi-static) too, once on
# 2 threads and once on 1 (~8 and ~11 minutes, 4.3 GB of memory). The explicit integrator is not run at full
# fidelity: at the settings that converge at default fidelity it would take, scaled from that run (21x the
# particles, a third of the time step), some 15 hours here.
#
# Usage: bench/run_studies.sh [--build DIR] [--reps R] [--no-paper] [--full]
#   --build DIR   creepdem build tree (default: build)
#   --reps R      runs of each creep_validation configuration, median reported (default 3)
#   --no-paper    skip paper.yaml (about 7 minutes on 2 cores)
#   --full        add the full-fidelity quasi-static rows (about 20 more minutes)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build="$root/build"
reps=3
paper=1
full=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --reps) reps=$2; shift 2 ;;
    --no-paper) paper=0; shift ;;
    --full) full=1; shift ;;
    -h|--help) sed -n 2,15p "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
source "$here/setup_run.sh"

stage_s() { sed -n "s/.*stage $2 done in \([0-9.]*\) s.*/\1/p" "$1/log.txt"; }
total_s() { sed -n 's/.*\] done in \([0-9.]*\) s$/\1/p' "$1/log.txt"; }

# One configuration, `reps` times: a table row with the medians (whole run, mortar_fill, loading).
row() {  # label threads extra-args...
  local label=$1 threads=$2; shift 2
  local runs="$work/runs.txt"
  : > "$runs"
  for r in $(seq 1 "$reps"); do
    "$cli" run pipelines/creep_validation.yaml --out "$work/cv" --threads "$threads" --quiet --no-report \
      --no-snapshots "$@" > /dev/null
    echo "$(total_s "$work/cv") $(stage_s "$work/cv" mortar_fill) $(stage_s "$work/cv" loading)" >> "$runs"
  done
  cp "$work/cv/curves.csv" "$work/${label}_$threads.csv"
  python3 - "$label" "$threads" "$runs" <<'EOF'
import statistics, sys
label, threads, path = sys.argv[1:4]
rows = [list(map(float, l.split())) for l in open(path) if l.strip()]
med = [statistics.median(c) for c in zip(*rows)]
print(f"| {label} | {threads} | {med[0]:.1f} [{min(r[0] for r in rows):.1f}-{max(r[0] for r in rows):.1f}] | "
      f"{med[1]:.1f} | {med[2]:.1f} |")
EOF
}

echo "Measured $(date -u '+%Y-%m-%d %H:%M UTC') on $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'),"\
     "$(nproc) cores; load average $(cut -d' ' -f1-3 /proc/loadavg) before; build $(git -C "$root" rev-parse --short HEAD)."
echo "creep_validation (3 h of creep at 0.6 MPa, 40 C, seed 1): $reps run(s) of each, medians [min-max] of the whole run;"
echo "\`bash bench/run_studies.sh\`."
echo
echo "| creep_validation | threads | whole run, s | mortar_fill, s | loading, s |"
echo "|---|---|---|---|---|"
row "quick, quasi-static" 1 --fidelity quick
row "quick, quasi-static" 2 --fidelity quick
row "default, quasi-static" 1
row "default, quasi-static" 2
row "quick, explicit dt 0.5 s" 1 --fidelity quick --set stages.loading.integrator=dynamic
row "quick, explicit dt 0.5 s" 2 --fidelity quick --set stages.loading.integrator=dynamic
converged="quick, explicit dt_growth 3e-5, ramp 50000 steps"
reps_all=$reps reps=1
row "$converged" 1 --fidelity quick --set stages.loading.integrator=dynamic --set stages.loading.dt_growth=3e-5 \
  --set stages.loading.dt=5s --set stages.loading.ramp_steps=50000
# The same two at default fidelity, on 2 threads (against the 2-thread quasi-static run, which is the 1-thread one).
converged_default="default, explicit dt_growth 1e-5, ramp 50000 steps"
row "default, explicit dt 0.5 s" 2 --set stages.loading.integrator=dynamic
row "$converged_default" 2 --set stages.loading.integrator=dynamic --set stages.loading.dt_growth=1e-5 \
  --set stages.loading.dt=5s --set stages.loading.ramp_steps=50000
if [ "$full" = 1 ]; then
  row "full, quasi-static" 2 --fidelity full
  row "full, quasi-static" 1 --fidelity full
fi
reps=$reps_all
echo
echo "(The explicit rows$([ "$full" = 1 ] && echo " and the full-fidelity ones"): one run each.)"
echo "Explicit against quasi-static at the same fidelity and thread count, strain at the quasi-static sample times"
echo "(\`bench/compare_curves.py\`; from 10 s = the end of the ramp):"
for explicit in "quick, explicit dt 0.5 s" "$converged"; do
  echo
  echo "$explicit:"
  echo
  python3 "$here/compare_curves.py" "$work/quick, quasi-static_1.csv" "$work/${explicit}_1.csv" 3 10 886 | sed 's/^/    /'
done
for explicit in "default, explicit dt 0.5 s" "$converged_default"; do
  echo
  echo "$explicit (2 threads):"
  echo
  python3 "$here/compare_curves.py" "$work/default, quasi-static_2.csv" "$work/${explicit}_2.csv" 3 10 886 | sed 's/^/    /'
done
if [ "$full" = 1 ]; then
  echo
  echo "full, quasi-static: 1 thread against 2 (the same numbers expected: a run does not depend on its thread count):"
  echo
  python3 "$here/compare_curves.py" "$work/full, quasi-static_2.csv" "$work/full, quasi-static_1.csv" 3 10 886 | \
    sed 's/^/    /'
  echo
  echo "full, quasi-static (2 threads) against datasets/creep_validation_full_fidelity.csv:"
  echo
  python3 "$here/compare_curves.py" "$root/datasets/creep_validation_full_fidelity.csv" \
    "$work/full, quasi-static_2.csv" 3 10 886 | sed 's/^/    /'
fi
if [ "$paper" = 1 ]; then
  echo
  echo "| paper.yaml at default (27 creep tests) | wall |"
  echo "|---|---|"
  for jobs in 2 1; do
    start=$(date +%s.%N)
    "$cli" run pipelines/paper.yaml --out "$work/paper" --threads 2 --jobs "$jobs" --quiet > /dev/null
    end=$(date +%s.%N)
    python3 -c "import sys; s = float(sys.argv[2]) - float(sys.argv[1]); print(f'| --threads 2 --jobs $jobs | {int(s // 60)} min {s % 60:.0f} s |')" "$start" "$end"
    rm -rf "$work/paper"
  done
fi
