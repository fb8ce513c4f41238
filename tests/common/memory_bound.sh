# Sourced by script tests that bound a program's memory.
# memory_bound BIN KB: prints the shell command that bounds BIN to KB kilobytes: `ulimit -v KB`,
# or, when BIN is built with AddressSanitizer (make test-asan), ASan's own hard_rss_limit_mb:
# ASan reserves terabytes of shadow address space, so any ulimit -v aborts it at start.
memory_bound() {
  if ldd "$1" 2>/dev/null | grep -q libasan; then
    echo "export ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}hard_rss_limit_mb=$(($2 / 1000))"
  else
    echo "ulimit -v $2"
  fi
}
