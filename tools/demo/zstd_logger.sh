#!/usr/bin/env bash
# lcm-logger writing through zstd: the LCM event log a rover keeps, compressed while it is written
# (issue 17: the 8-minute demo log is 46 MB raw, 17.5 MB at zstd -3 for ~2 s of CPU). The file is a
# standard zstd frame around a standard LCM log: `zstd -d polibot.lcmlog.zst` gives the log that
# lcm-logplayer, lcm-spy and polibot-replay read.
#   zstd_logger.sh OUT.lcmlog.zst [lcm-logger options...]
# polibot-launch stops a process with SIGTERM to its process group: lcm-logger then closes its log,
# zstd (which ignores SIGINT/SIGTERM here, so a signal never truncates the frame or makes zstd
# delete its output) reads the end of the pipe and finishes the frame, and this script exits with
# lcm-logger's status.
set -euo pipefail
out="$1"; shift
command -v zstd > /dev/null || { echo "zstd_logger.sh: zstd not found (make deps installs it)" >&2; exit 2; }
dir="$(mktemp -d)"; fifo="$dir/log"
mkfifo "$fifo"
( trap '' INT TERM; exec zstd -q -3 -f -o "$out" < "$fifo" ) &
zstd_pid=$!
lcm-logger "$@" -f "$fifo" &
logger_pid=$!
trap '' INT TERM   # set after lcm-logger started: the group's SIGTERM is for lcm-logger to act on
rc=0
wait "$logger_pid" || rc=$?
wait "$zstd_pid" || { echo "zstd_logger.sh: zstd failed" >&2; rc=2; }
rm -rf "$dir"
# lcm-logger's exit on SIGTERM is the normal end of a run
[ "$rc" = 143 ] && rc=0
exit "$rc"
