#!/usr/bin/env bash
# Builds and runs the libFuzzer targets of tests/fuzz (issue 16).
#
#   tools/fuzz/run_fuzz.sh smoke            every target: regressions once, then FUZZ_SMOKE_S (5) s
#                                           on a copy of its checked-in seeds (what `make test` runs)
#   tools/fuzz/run_fuzz.sh long [SECONDS]   every target for SECONDS (default 600) each, growing the
#                                           corpus in <fuzz build>/corpus/<target>; crashes are kept
#                                           in <fuzz build>/crashes/<target>/ (`make fuzz`)
#   FUZZ_TARGETS="fuzz_candump fuzz_dtm"    only these targets
#
# The fuzz build is a separate CMake build with clang-14 (POLIBOT_FUZZ=ON: ASan + UBSan + coverage)
# in $FUZZ_BUILD (default <repo>/build-fuzz). Every run has -rss_limit_mb (2048) and -timeout (10 s
# per input), so an input that takes unbounded memory or time fails the run.
# A crash found: add the input to tests/fuzz/regressions/<target>/ with the fix.
set -euo pipefail
mode=${1:-smoke}
S="${POLIBOT_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}"
FB="${FUZZ_BUILD:-$S/build-fuzz}"
CXX=${FUZZ_CXX:-clang++-14}; CC=${FUZZ_CC:-clang-14}
RSS_MB=${FUZZ_RSS_MB:-2048}
# clang-14 + libfuzzer-14-dev + libclang-rt-14-dev (the sanitizer and fuzzer runtimes)
probe="$(mktemp -d)"
echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' \
  > "$probe/p.cpp"
if ! command -v "$CXX" >/dev/null || \
   ! "$CXX" -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" >/dev/null 2>&1; then
  rm -rf "$probe"
  echo "SKIP: $CXX cannot build a fuzzer (make deps installs clang-14 libfuzzer-14-dev libclang-rt-14-dev)"
  exit 0
fi
rm -rf "$probe"
targets=${FUZZ_TARGETS:-"fuzz_can_codec fuzz_candump fuzz_udpbus fuzz_lcm_messages fuzz_lcm_log fuzz_movingai fuzz_dtm fuzz_params fuzz_terrain_model fuzz_nodes fuzz_demo_monitor fuzz_terrain_patch_delta"}

if [ ! -f "$FB/build.ninja" ]; then
  mkdir -p "$FB"
  cmake -S "$S" -B "$FB" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPOLIBOT_FUZZ=ON \
    -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_C_COMPILER="$CC" > "$FB/configure.log" 2>&1 \
    || { cat "$FB/configure.log"; exit 1; }
fi
# shellcheck disable=SC2086
nice -n 5 ninja -C "$FB" -j "${FUZZ_JOBS:-2}" $targets

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
common=(-rss_limit_mb="$RSS_MB" -timeout=10 -max_len=262144 -print_final_stats=1)
fail=0
summary=()
for t in $targets; do
  bin="$FB/fuzz/$t"
  seeds="$S/tests/fuzz/corpus/$t"
  regs="$S/tests/fuzz/regressions/$t"
  log="$FB/logs/$t.$mode.log"; mkdir -p "$FB/logs"
  # 1. every regression input once (files given directly: no fuzzing, each must pass)
  if [ -d "$regs" ] && [ -n "$(ls -A "$regs" 2>/dev/null)" ]; then
    if ! "$bin" "${common[@]}" "$regs"/* > "$log.regressions" 2>&1; then
      echo "FAIL: $t regression input crashes again:"; tail -40 "$log.regressions"; fail=1; continue
    fi
  fi
  # 2. fuzzing from the seeds
  if [ "$mode" = smoke ]; then
    secs=${FUZZ_SMOKE_S:-5}
    corpus="$(mktemp -d)"; cp -r "$seeds"/. "$corpus"/ 2>/dev/null || true
    artifacts="$FB/crashes/$t/"
  else
    secs=${2:-600}
    corpus="$FB/corpus/$t"; mkdir -p "$corpus"; cp -rn "$seeds"/. "$corpus"/ 2>/dev/null || true
    artifacts="$FB/crashes/$t/"
  fi
  mkdir -p "$artifacts"
  set +e
  "$bin" "${common[@]}" -max_total_time="$secs" -artifact_prefix="$artifacts" "$corpus" > "$log" 2>&1
  rc=$?
  set -e
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1 || true)
  cov=$( (grep -o 'cov: [0-9]*' "$log" || true) | tail -1 | cut -d' ' -f2)
  [ "$mode" = smoke ] && rm -rf "$corpus"
  if [ "$rc" != 0 ]; then
    echo "FAIL: $t (exit $rc) after ${runs:-?} runs; input in $artifacts"; tail -60 "$log"; fail=1
  fi
  summary+=("$t: ${runs:-0} runs in ${secs} s, coverage ${cov:-?}, exit $rc")
done
printf '%s\n' "${summary[@]}"
[ "$fail" = 0 ] && echo "fuzz $mode: all targets passed" || { echo "fuzz $mode: FAILED"; exit 1; }
