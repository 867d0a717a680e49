#!/bin/bash
# Instructions per contact update of the Hooke-box benchmark, counted by valgrind (callgrind), in total and by
# part of the step: a number that, unlike a wall time on this shared virtual machine (whose speed varies by
# 10-30% from hour to hour), is the same in every run of one binary, so that two builds of the kernel can be
# compared without alternating timed runs. It is not a time: fewer instructions can still run slower (see
# "Instructions per contact update" in bench/README.md), so time a change too (bench/run_compare.sh).
#
# Two runs, of --short and --long steps, on one thread; their difference leaves out reading the packing and the
# first neighbour build, and is divided by the steps between them times the mean number of contacts.
#
# Usage: bench/count_instructions.sh [--build DIR] [--short N] [--long N]
#   --build DIR   creepdem build tree with bin/creepdem and plugins/ (default: build)
#   --short N     steps of the first run (default 100)
#   --long N      steps of the second run (default 200); both take about 75 s at the defaults
# Needs: valgrind (Debian's valgrind package), python3.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build="$root/build"
short=100
long=200
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --short) short=$2; shift 2 ;;
    --long) long=$2; shift 2 ;;
    -h|--help) sed -n 2,15p "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$build/bin/creepdem" ] || { echo "no creepdem in '$build'; pass --build DIR" >&2; exit 2; }
command -v valgrind > /dev/null || { echo "valgrind not found (apt-get install valgrind)" >&2; exit 2; }
[ "$short" -ge 1 ] && [ "$long" -gt "$short" ] ||
  { echo "need 1 <= --short < --long (got $short, $long)" >&2; exit 2; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
packing="$root/bench/data/hooke_box_packing.txt"
for steps in "$short" "$long"; do
  OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$work/cg_$steps.out" \
    "$build/bin/creepdem" bench hooke-box --packing "$packing" --steps "$steps" --threads 1 --json \
    > "$work/run_$steps.json" 2> "$work/valgrind_$steps.log" ||
    { echo "valgrind run of $steps steps failed; its log:" >&2; cat "$work/valgrind_$steps.log" >&2; exit 1; }
  callgrind_annotate --threshold=100 "$work/cg_$steps.out" > "$work/annotate_$steps.txt"
done

python3 - "$work" "$short" "$long" "$build" <<'EOF'
import json, re, sys
work, short, long_, build = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]

# Each function's own (exclusive) instruction count, from callgrind_annotate's table.
def functions(steps):
    counts = {}
    for line in open(f"{work}/annotate_{steps}.txt"):
        m = re.match(r"\s*([\d,]+) \([\s\d.]+%\)\s+(\S.*)$", line)
        if m and "PROGRAM TOTALS" not in line and not m.group(2).startswith("=>"):
            counts[m.group(2)] = counts.get(m.group(2), 0) + int(m.group(1).replace(",", ""))
    return counts

# Parts of a step, by function name (a build without -g has no source files in the profile; with -g the passes of
# the pair loop may show as functions of their own).
def part(name):
    if re.search(r"pair_loop|PairKernel|compute_forces|continued_particles|wall_sums|ForceSums", name):
        return "pair loop (forces.cpp: geometry, law input, tangent turns, sums)"
    if "ContactThunks" in name or "libcreepdem_" in name: return "contact laws (plugins)"
    if re.search(r"integrate_|between_steps|deform_box|of_bodies", name): return "integration (integrate.cpp)"
    if re.search(r"rebuild_pairs|needs_rebuild|neighbor", name): return "neighbour list (neighbor.cpp)"
    return "other"

a, b = functions(short), functions(long_)
run = json.load(open(f"{work}/run_{long_}.json"))
contacts = 0.5 * (run["contacts_first"] + run["contacts_last"])
updates = (long_ - short) * contacts
parts = {}
for name in set(a) | set(b):
    parts[part(name)] = parts.get(part(name), 0) + b.get(name, 0) - a.get(name, 0)
total = sum(parts.values())
print(f"Hooke box, {build}/bin/creepdem, one thread: instructions between steps {short} and {long_} "
      f"(valgrind --tool=callgrind), per contact update ({contacts:.0f} contacts, mean of the first and last step "
      f"of the {long_}-step run)")
print()
print("| part of the step | instructions per contact update | share |")
print("|---|---|---|")
for name, n in sorted(parts.items(), key=lambda kv: -kv[1]):
    print(f"| {name} | {n / updates:.1f} | {100 * n / total:.1f} % |")
print(f"| **all** | **{total / updates:.1f}** | 100 % |")
EOF
