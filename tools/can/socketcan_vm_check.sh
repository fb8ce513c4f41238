#!/usr/bin/env bash
# Runs the SocketCAN transport tests on a real vcan0 inside a qemu micro-VM (this CI kernel has no
# AF_CAN). Uses the HIL VM image (kernel + initrd whose /init runs the kernel argument hil_cmd= in
# a chroot of the host filesystem, results in /mnt — tools/hil/README.md).
#   tools/can/socketcan_vm_check.sh BUILD_DIR [VMLINUZ INITRD]
# Checks: test_can_socketcan on vcan0, cansend -> polibot-candecode, polibot-canplay -> candump -L.
set -euo pipefail
build=$(cd "${1:?usage: $0 BUILD_DIR [VMLINUZ INITRD]}" && pwd)
kernel=${2:-$build/hil/vmlinuz}
initrd=${3:-$build/hil/initrd.gz}
[ -f "$kernel" ] && [ -f "$initrd" ] || { echo "no VM image ($kernel, $initrd)"; exit 2; }
results=$(mktemp -d)
guest=$build/socketcan_vm_guest.sh
cat > "$guest" <<GUEST
#!/bin/sh
ip link add dev vcan0 type vcan && ip link set up vcan0
$build/tests/test_can_socketcan > /mnt/gtest.txt 2>&1; echo "rc=\$?" > /mnt/gtest.rc
$build/bin/polibot-candecode socketcan:vcan0 --count 1 > /mnt/decode.txt 2>&1 &
sleep 1; cansend vcan0 140#0A00000000000000; sleep 1
candump -L vcan0 > /mnt/candump.txt & cpid=\$!
sleep 1
printf '(1.000000) vcan0 150#0102030405060708\n(1.010000) vcan0 12345678#AABB\n' > /mnt/play.log
$build/bin/polibot-canplay /mnt/play.log socketcan:vcan0 > /mnt/play.txt 2>&1
sleep 1; kill \$cpid
GUEST
chmod +x "$guest"
timeout 600 qemu-system-x86_64 -accel tcg -m 512 -nographic -no-reboot -kernel "$kernel" -initrd "$initrd" \
  -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap \
  -virtfs local,path="$results",mount_tag=results,security_model=none \
  -append "console=ttyS0 quiet panic=-1 hil_cmd=$guest" > "$results/console.log" 2>&1
cat "$results/gtest.txt"
echo "--- cansend 140#0A00000000000000 seen by polibot-candecode (raw frame, no CRC: rejected):"
cat "$results/decode.txt"
echo "--- polibot-canplay -> candump -L:"
cat "$results/candump.txt"
grep -q "rc=0" "$results/gtest.rc"
grep -q "0x140 IMU_ACCEL .*REJECTED bad_checksum" "$results/decode.txt"
grep -q "vcan0 150#0102030405060708" "$results/candump.txt"
grep -q "vcan0 12345678#AABB" "$results/candump.txt"
echo "socketcan VM check: OK"
rm -rf "$results" "$guest"
