# Sourced by script tests that bound a program's memory.
# memory_bound BIN KB: prints the shell command that bounds BIN to KB kilobytes: `ulimit -v KB`,
# or, when BIN is built with AddressSanitizer (make test-asan), ASan's own hard_rss_limit_mb:
# ASan reserves terabytes of shadow address space, so any ulimit -v aborts it at start.
memory_bound() {
  # grep reads all of ldd's output: with grep -q, ldd could get SIGPIPE when grep quit at the
  # match, and under the callers' `set -o pipefail` that made the test fall back to `ulimit -v` at
  # random, which aborts ASan at start (test_cli_hostile under make test-asan, 1 run in a few)
  if ldd "$1" 2>/dev/null | grep libasan > /dev/null; then
    echo "export ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}hard_rss_limit_mb=$(($2 / 1000))"
  else
    echo "ulimit -v $2"
  fi
}
