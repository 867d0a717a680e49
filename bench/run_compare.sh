#!/bin/bash
# The Hooke-box benchmark, creepdem against LAMMPS on this machine, run alternately (ours, LAMMPS, ours, ...)
# at 1 thread / 1 MPI rank and at 2 threads / 2 ranks, REPS times each; prints a Markdown report (the
# results section of bench/README.md) with medians, ranges, the ratio of particle-steps per second, the
# 1 -> 2 scaling, the check values, and this machine's memory bandwidth (membw.c of the anchors).
#
# Usage: bench/run_compare.sh [--build DIR] [--native-build DIR] [--steps N] [--reps R] [--anchors DIR]
#                             [--studies] [--full]
#   --build DIR         creepdem build tree with bin/creepdem and plugins/ (default: build-bench, else build)
#   --native-build DIR  a second tree configured with -DCREEPDEM_NATIVE=ON, reported as its own rows
#   --steps N           time steps per run (default 5000, the anchors' benchmark)
#   --reps R            repetitions of every configuration (default 3)
#   --anchors DIR       the anchors' perf folder (default /work/shared/anchors/perf; read-only is fine:
#                       LAMMPS runs on a copy)
#   --studies           then the studies' wall times too (bench/run_studies.sh, about 25 more minutes): the
#                       whole results section of bench/README.md from one command
#   --full              with --studies: creep_validation at full fidelity too (about 20 more minutes)
# Needs: lmp and mpirun (Debian's lammps package), gcc (for membw), python3.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=""
native=""
steps=5000
reps=3
anchors=/work/shared/anchors/perf
studies=0
full_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --native-build) native=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --reps) reps=$2; shift 2 ;;
    --anchors) anchors=$2; shift 2 ;;
    --studies) studies=1; shift ;;
    --full) full_args=(--full); shift ;;
    -h|--help) sed -n 2,19p "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
if [ -z "$build" ]; then
  for b in "$root/build-bench" "$root/build"; do [ -x "$b/bin/creepdem" ] && build=$b && break; done
fi
[ -x "$build/bin/creepdem" ] || { echo "no creepdem in '$build'; pass --build DIR" >&2; exit 2; }
command -v lmp > /dev/null || { echo "lmp not found (apt-get install lammps)" >&2; exit 2; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$anchors/." "$work/"
chmod -R u+w "$work"
packing="$root/bench/data/hooke_box_packing.txt"
log="$work/runs.tsv"  # code threads rep wall_s pressure contacts0 contacts1 builds B/particle B/pair B/contact pairs cpu_s
mpi="mpirun --allow-run-as-root --oversubscribe --bind-to core"

run_ours() {  # label tree threads rep
  local out
  out=$(OMP_NUM_THREADS=$3 OMP_PROC_BIND=true OMP_PLACES=cores \
        "$2/bin/creepdem" bench hooke-box --packing "$packing" --steps "$steps" --threads "$3" --json)
  python3 - "$1" "$3" "$4" "$out" >> "$log" <<'EOF'
import json, sys
label, t, rep, out = sys.argv[1:5]
r = json.loads(out)
print("\t".join(map(str, [label, t, rep, r["wall_s"], r["pressure_pa"], r["contacts_first"], r["contacts_last"],
                          r["neighbor_builds"], r["bytes_per_particle"], r["bytes_per_pair"], r["bytes_per_contact"],
                          r["pairs"], r["cpu_s"]])))
EOF
}

run_lammps() {  # ranks rep
  local l="$work/lmp_np$1_r$2.log"
  (cd "$work" && if [ "$1" = 1 ]; then
     OMP_NUM_THREADS=1 lmp -var nsteps "$steps" -in bench.lmp -log "$l" -screen none
   else
     OMP_NUM_THREADS=1 $mpi -np "$1" lmp -var nsteps "$steps" -in bench.lmp -log "$l" -screen none
   fi)
  python3 - "$1" "$2" "$l" >> "$log" <<'EOF'
import re, sys
ranks, rep, path = sys.argv[1:4]
txt = open(path).read()
wall = float(re.findall(r"Loop time of ([0-9.eE+-]+) on", txt)[-1])
cpu_pct = float(re.findall(r"([0-9.]+)% CPU use with", txt)[-1])  # per rank, of the loop time
lines = txt.splitlines()
k = next(i for i, l in enumerate(lines) if l.split()[:1] == ["Step"])
rows = []
for l in lines[k + 1:]:
    w = l.split()
    if not w or not w[0].isdigit(): break
    rows.append(w)
print("\t".join(map(str, ["LAMMPS", ranks, rep, wall, rows[-1][2], rows[0][4], rows[-1][4], "", "", "", "", "",
                          wall * cpu_pct / 100 * int(ranks)])))
EOF
}

load_before=$(cut -d' ' -f1-3 /proc/loadavg)
for t in 1 2; do
  for r in $(seq 1 "$reps"); do
    run_ours creepdem "$build" "$t" "$r"
    run_lammps "$t" "$r"
    if [ -n "$native" ]; then run_ours creepdem-native "$native" "$t" "$r"; fi
  done
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

# This machine's memory bandwidth and FMA rate (the anchors' membw.c, built as they did).
gcc -O3 -march=native -fno-tree-loop-distribute-patterns -o "$work/membw" "$work/membw.c"
"$work/membw" 200 > "$work/membw_dram.txt"
"$work/membw" 4 > "$work/membw_cache.txt"
# ... and how the bandwidth grows from one core to two (bench/triad_threads.c): DRAM-sized and cache-sized arrays.
gcc -O3 -march=native -fopenmp -fno-tree-loop-distribute-patterns -o "$work/triad_threads" "$here/triad_threads.c"
for t in 1 2; do
  for mb in 200 8; do OMP_NUM_THREADS=$t OMP_PROC_BIND=true "$work/triad_threads" "$mb"; done
done > "$work/triad_threads.txt"

python3 - "$log" "$steps" "$reps" "$load_before" "$load_after" "$work/membw_dram.txt" "$work/membw_cache.txt" \
  "$build" "$native" "$work/triad_threads.txt" <<'EOF'
import re, statistics, sys, platform, subprocess
log, steps, reps, lb, la, dram, cache, build, native, triads = sys.argv[1:11]
steps = int(steps)
rows = [l.rstrip("\n").split("\t") for l in open(log)]
N = 20000
groups = {}
for r in rows:
    groups.setdefault((r[0], int(r[1])), []).append(r)
def pss(wall): return N * steps / wall
def med(g): return statistics.median(float(r[3]) for r in g)
# Other work on the machine (a virtual machine: its host's load is invisible here) only ever slows a run down, so
# the fastest run of each configuration is the closest to the code's own speed; both ratios are printed.
def fastest(g): return min(float(r[3]) for r in g)
cpu = subprocess.run(["sh", "-c", "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"], capture_output=True,
                     text=True).stdout.strip()
print(f"Measured {subprocess.run(['date', '-u', '+%Y-%m-%d %H:%M UTC'], capture_output=True, text=True).stdout.strip()}"
      f" on {cpu}, {subprocess.run(['nproc'], capture_output=True, text=True).stdout.strip()} cores; "
      f"load average {lb} before, {la} after (other jobs share this machine).")
print(f"{steps} steps, {reps} runs of each configuration, ours and LAMMPS alternating. "
      "Wall = the step loop only (LAMMPS: its `Loop time`); on two threads ours starts it after its threads spun "
      "together for 0.3 s, untimed (`--warm-up-ms`: bench/README.md, \"A cold second core\"). Median [min-max].\n")
print("| code | threads / ranks | wall s | particle-steps/s | contact updates/s | CPU share | pressure at end, Pa | contacts (mean of first, last) |")
print("|---|---|---|---|---|---|---|---|")
labels = [l for l in ("creepdem", "creepdem-native", "LAMMPS") if any(k[0] == l for k in groups)]
for t in (1, 2):
    for lab in labels:
        g = groups.get((lab, t))
        if not g: continue
        w = sorted(float(r[3]) for r in g)
        m = statistics.median(w)
        c = 0.5 * (float(g[0][5]) + float(g[0][6]))
        name = {"creepdem": "creepdem (default build)", "creepdem-native": "creepdem (-DCREEPDEM_NATIVE=ON)",
                "LAMMPS": "LAMMPS 29 Sep 2021"}[lab]
        # CPU share: CPU time of the run's threads or ranks over (wall x threads); below 100 % the
        # machine was busy with other work and the run waited for a core.
        share = statistics.median(float(r[12]) / (float(r[3]) * t) for r in g)
        print(f"| {name} | {t} | {m:.2f} [{w[0]:.2f}-{w[-1]:.2f}] | {pss(m):.3g} | {c * steps / m:.3g} | "
              f"{100 * share:.0f} % | {float(g[0][4]):.1f} | {c:.0f} |")
print()
for lab in [l for l in labels if l != "LAMMPS"]:
    for t in (1, 2):
        if (lab, t) in groups and ("LAMMPS", t) in groups:
            print(f"* {lab}, {t} thread(s) vs LAMMPS {t} rank(s): **{med(groups[('LAMMPS', t)]) / med(groups[(lab, t)]):.2f}x** "
                  f"the particle-steps per second (ratio of medians; of the fastest runs "
                  f"{fastest(groups[('LAMMPS', t)]) / fastest(groups[(lab, t)]):.2f}x)")
    if (lab, 1) in groups and (lab, 2) in groups:
        print(f"* {lab} speed-up 1 -> 2 threads: {med(groups[(lab, 1)]) / med(groups[(lab, 2)]):.2f}x "
              f"(fastest runs: {fastest(groups[(lab, 1)]) / fastest(groups[(lab, 2)]):.2f}x)")
if ("LAMMPS", 1) in groups and ("LAMMPS", 2) in groups:
    print(f"* LAMMPS speed-up 1 -> 2 ranks: {med(groups[('LAMMPS', 1)]) / med(groups[('LAMMPS', 2)]):.2f}x "
          f"(fastest runs: {fastest(groups[('LAMMPS', 1)]) / fastest(groups[('LAMMPS', 2)]):.2f}x)")
ours = groups.get(("creepdem", 1))
if ours:
    r = ours[0]
    print(f"* creepdem storage: {float(r[8]):.0f} B per particle, {float(r[9]):.0f} B per candidate pair, "
          f"{float(r[10]):.0f} B of pair list per contact ({r[11]} pairs in the list at the end), "
          f"{r[7]} neighbour rebuild(s) in the run")
def grab(path, key):
    m = re.search(key + r"\s*:\s*([0-9.]+) GB/s", open(path).read())
    return float(m.group(1)) if m else float("nan")
print(f"* memory bandwidth here (anchors' membw.c, one core, best of 10): DRAM (3 x 200 MB) triad "
      f"{grab(dram, 'triad'):.1f} GB/s, copy {grab(dram, 'copy'):.1f} GB/s; cache-resident (3 x 4 MB) triad "
      f"{grab(cache, 'triad'):.1f} GB/s")
tt = {(float(m.group(1)), int(m.group(2))): float(m.group(3)) for m in
      re.finditer(r"3 x ([0-9.]+) MB, threads (\d+): triad ([0-9.]+) GB/s", open(triads).read())}
def over_threads(mb, what):
    one, two = tt.get((mb, 1), float("nan")), tt.get((mb, 2), float("nan"))
    return f"{what} (3 x {mb:.0f} MB) {one:.1f} GB/s on one core, {two:.1f} on two ({two / one:.2f}x)"
print(f"* triad over threads (bench/triad_threads.c, best of 10): {over_threads(200.0, 'DRAM')}; "
      f"{over_threads(8.0, 'cache-sized')}")
fma = re.search(r"([0-9.]+) GFLOP/s", open(dram).read())
if fma: print(f"* FMA peak-ish, one core: {float(fma.group(1)):.1f} GFLOP/s")
EOF
if [ "$studies" = 1 ]; then
  echo
  bash "$here/run_studies.sh" --build "$build" --reps "$reps" "${full_args[@]}"
fi
