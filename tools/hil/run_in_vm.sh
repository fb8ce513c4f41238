#!/usr/bin/env bash
# Boots the HIL micro-VM (TCG: KVM hangs on these machines) and runs SCRIPT (an absolute host path,
# run as /bin/sh SCRIPT inside the chroot of the host filesystem, read-only) with RESULTS_DIR
# writable at /mnt in the guest (also its TMPDIR, /mnt/tmp). Prints the guest console; exits with the script's status.
set -euo pipefail
vm="${1:?usage: run_in_vm.sh VMDIR RESULTS_DIR SCRIPT [TIMEOUT_S]}"
results="${2:?}"; script="${3:?}"; timeout_s="${4:-280}"
mkdir -p "$results"
console="$results/console.log"
timeout "$timeout_s" qemu-system-x86_64 -accel tcg -smp 2 -m 1024 -nographic -no-reboot \
  -kernel "$vm/vmlinuz" -initrd "$vm/initrd.gz" \
  -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap \
  -virtfs local,path="$results",mount_tag=results,security_model=none \
  -append "console=ttyS0 quiet panic=-1 hil_cmd=$script" </dev/null | tee "$console" || true
status="$(sed -n 's/.*HIL: exit status \([0-9]*\).*/\1/p' "$console" | tail -1)"
[ -n "$status" ] || { echo "[hil] the VM did not report an exit status (timeout ${timeout_s}s?)"; exit 124; }
exit "$status"
