#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz with clang and runs each for a bounded time; usable from CI.
#
#   scripts/fuzz.sh [SECONDS_PER_HARNESS] [HARNESS...]      (default 60 s; fuzz_pipeline fuzz_curves)
#
# Environment: BUILD_DIR (default <repo>/build-fuzz-clang), JOBS (default 2), FUZZ_TIME (seconds, when no
# argument), FUZZ_RSS_MB (default 2048). Installs clang-14 + libFuzzer via apt when they are missing.
# Each harness first replays tests/fuzz/regressions/<name>/ (fixed findings must stay fixed; files named
# known_* are open findings and are only reported), then fuzzes from a work copy of tests/fuzz/corpus_<name>/
# (the seeds in the source tree are never modified). New crashing inputs land in
# BUILD_DIR/fuzz_findings/<harness>/. Exit status: 0 when nothing was found, 1 on any finding, 2 on a setup error.
set -uo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-${FUZZ_TIME:-60}}
[ $# -gt 0 ] && shift
harnesses=("$@")
[ ${#harnesses[@]} -eq 0 ] && harnesses=(fuzz_pipeline fuzz_curves)
build=${BUILD_DIR:-$root/build-fuzz-clang}
jobs=${JOBS:-2}
rss_mb=${FUZZ_RSS_MB:-2048}

die() { echo "fuzz.sh: $*" >&2; exit 2; }
[[ "$seconds" =~ ^[0-9]+$ ]] || die "SECONDS_PER_HARNESS must be a whole number, got '$seconds'"

# --- clang with libFuzzer -------------------------------------------------------------------------------
pick_clang() {
  for v in -14 ""; do
    if command -v "clang++$v" >/dev/null && command -v "clang$v" >/dev/null; then CXX="clang++$v" CC="clang$v"; return 0; fi
  done
  return 1
}
libfuzzer_works() {
  local probe; probe=$(mktemp -d)
  echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' > "$probe/p.cpp"
  "$CXX" -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" >/dev/null 2>&1
  local ok=$?
  rm -rf "$probe"
  return $ok
}
if ! pick_clang || ! libfuzzer_works; then
  echo "fuzz.sh: clang with libFuzzer not found; installing clang-14 via apt" >&2
  sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq && \
    $sudo_cmd env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang-14 libclang-rt-14-dev libomp-14-dev \
    || die "apt-get install clang-14 libclang-rt-14-dev libomp-14-dev failed"
  pick_clang && libfuzzer_works || die "clang is installed but cannot link -fsanitize=fuzzer"
fi

# --- configure and build --------------------------------------------------------------------------------
cmake_args=(-S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCREEPDEM_FUZZ=ON
            -DCMAKE_C_COMPILER="$CC" -DCMAKE_CXX_COMPILER="$CXX")
# Until tests/CMakeLists.txt adds the fuzz folder itself, include it at the end of the top-level configure
# (a deferred call may not add_subdirectory; tests/fuzz/CMakeLists.txt works either way).
if ! grep -q 'add_subdirectory(fuzz)' "$root/tests/CMakeLists.txt"; then
  mkdir -p "$build"
  hook="$build/fuzz_subdirectory_hook.cmake"
  echo 'cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL include ${CMAKE_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)' > "$hook"
  cmake_args+=(-DCMAKE_PROJECT_INCLUDE="$hook")
fi
mkdir -p "$build"
cmake "${cmake_args[@]}" >"$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; die "cmake configure failed"; }
cmake --build "$build" -j"$jobs" --target "${harnesses[@]}" >"$build/build.log" 2>&1 \
  || { tail -50 "$build/build.log" >&2; die "build failed (log: $build/build.log)"; }

# --- run ------------------------------------------------------------------------------------------------
status=0
summary=()
for h in "${harnesses[@]}"; do
  exe="$build/tests/fuzz/$h"
  [ -x "$exe" ] || die "no harness $exe"
  short=${h#fuzz_}
  seeds="$root/tests/fuzz/corpus_$short"
  work="$build/fuzz_corpus/$h"
  findings="$build/fuzz_findings/$h"
  mkdir -p "$work" "$findings"
  [ -d "$seeds" ] && cp -n "$seeds"/* "$work"/ 2>/dev/null

  # Replay the regression inputs one by one (each must load or be refused with creepdem::Error).
  replay_fail=0 known_open=0
  for f in "$root/tests/fuzz/regressions/$short"/*; do
    [ -f "$f" ] || continue
    if ! "$exe" -rss_limit_mb="$rss_mb" "$f" >"$findings/replay_$(basename "$f").log" 2>&1; then
      case "$(basename "$f")" in
        known_*) known_open=$((known_open + 1)); echo "$h: open finding still reproduces: $f" >&2 ;;
        *) replay_fail=$((replay_fail + 1)); echo "$h: REGRESSION: $f (log: $findings/replay_$(basename "$f").log)" >&2 ;;
      esac
    fi
  done

  before=$(find "$findings" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  log="$build/fuzz_$h.log"
  echo "== $h: fuzzing for $seconds s (corpus $work, findings $findings)" >&2
  "$exe" "$work" -max_total_time="$seconds" -rss_limit_mb="$rss_mb" -timeout=10 -print_final_stats=1 \
         -artifact_prefix="$findings/" >"$log" 2>&1
  rc=$?
  after=$(find "$findings" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  new=$((after - before))
  execs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | tail -1 | grep -oE '[0-9]+$')
  speed=$(grep -oE 'stat::average_exec_per_sec: *[0-9]+' "$log" | tail -1 | grep -oE '[0-9]+$')
  corpus=$(find "$work" -type f | wc -l)
  if [ "$rc" -ne 0 ] || [ "$new" -gt 0 ]; then
    status=1
    echo "$h: FINDING (exit $rc); the report:" >&2
    grep -E 'ERROR:|runtime error|FINDING|terminate called|what\(\)|SUMMARY|Test unit written' "$log" | head -20 >&2
  fi
  [ "$replay_fail" -gt 0 ] && status=1
  summary+=("$(printf '%-14s executions %-10s exec/s %-7s corpus %-5s new findings %-3s regressions failing %s, open known %s' \
             "$h" "${execs:-?}" "${speed:-?}" "$corpus" "$new" "$replay_fail" "$known_open")")
done

echo "---- fuzz summary (${seconds} s per harness) ----"
printf '%s\n' "${summary[@]}"
exit $status
