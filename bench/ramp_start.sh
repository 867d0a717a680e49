#!/bin/bash
# How much the creep curve depends on the quasi-static solver's tie on rotations (settings.quasi_static_spin_tie),
# with the studies' start (the load ramps from zero as the side walls come off) and with a seated start (the
# specimen stands unconfined under 20% of the load for 10 s first, the strain zeroed there: loading's
# release_time). creep_validation at quick fidelity, one thread, 3 h; four quasi-static runs of ~5-10 s each.
# bench/README.md "Why the ramp's start has no unique answer" explains what the numbers mean.
#
# Usage: bench/ramp_start.sh [--build DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build="$root/build"
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    -h|--help) sed -n 2,8p "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
source "$here/setup_run.sh"

run() {  # out tie extra-args...
  local out=$1 tie=$2; shift 2
  "$cli" run pipelines/creep_validation.yaml --fidelity quick --threads 1 --quiet --no-report --no-snapshots \
    --out "$work/$out" --set settings.quasi_static_spin_tie="$tie" "$@" > /dev/null
}
seated=(--set stages.loading.release_time=10s --set stages.loading.seating_fraction=0.2)
run plain_4 1e-4
run plain_7 1e-7
run seated_4 1e-4 "${seated[@]}"
run seated_7 1e-7 "${seated[@]}"

echo "Measured $(date -u '+%Y-%m-%d %H:%M UTC'), build $(git -C "$root" rev-parse --short HEAD): creep_validation quick,"
echo "one thread; the curve with spin tie 1e-7 against the one with 1e-4 (the default), largest relative difference:"
for start in plain seated; do
  echo
  echo "$start start:"
  python3 "$here/compare_curves.py" "$work/${start}_4/curves.csv" "$work/${start}_7/curves.csv" 0 2 10 600
done
