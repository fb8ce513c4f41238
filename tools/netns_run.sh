#!/usr/bin/env bash
# Runs a command inside a private network namespace with loopback multicast, so LCM (UDP multicast)
# and the user-space CAN bus never put a packet on a real network. Needs root (or user namespaces).
set -euo pipefail
if [ "${POLIBOT_IN_NETNS:-0}" = 1 ]; then exec "$@"; fi
export POLIBOT_IN_NETNS=1
exec unshare -n -- sh -c 'ip link set lo up && ip link set lo multicast on && ip route add 239.0.0.0/8 dev lo && exec "$@"' sh "$@"
