#!/usr/bin/env bash
# Builds the HIL micro-VM: a stock Debian kernel (downloaded as a .deb, not installed) and a busybox
# initramfs that loads the CAN (can, can-raw, can-dev, vcan) and 9p modules, mounts the host's root
# filesystem read-only over virtio-9p plus one writable results folder, and chroots into the host
# to run the command given on the kernel command line. Output: OUTDIR/vmlinuz, OUTDIR/initrd.gz.
# Idempotent; exits 3 with a reason when qemu, busybox or the kernel package is unavailable.
set -euo pipefail
out="${1:?usage: make_vm.sh OUTDIR}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
[ -f "$out/vmlinuz" ] && [ -f "$out/initrd.gz" ] && { echo "[hil] VM image present in $out"; exit 0; }

command -v qemu-system-x86_64 >/dev/null || { echo "[hil] SKIP: qemu-system-x86_64 not installed (make deps)"; exit 3; }
[ -x /bin/busybox ] || { echo "[hil] SKIP: busybox-static not installed (make deps)"; exit 3; }
command -v cpio >/dev/null || { echo "[hil] SKIP: cpio not installed"; exit 3; }

work="$out/work"
rm -rf "$work"; mkdir -p "$work/pkg"
kpkg="$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')"
[ -n "$kpkg" ] || { echo "[hil] SKIP: cannot resolve the Debian kernel package (apt-get update?)"; exit 3; }
( cd "$work/pkg" && apt-get download "$kpkg" >/dev/null 2>&1 ) || { echo "[hil] SKIP: cannot download $kpkg"; exit 3; }
dpkg -x "$work"/pkg/*.deb "$work/kernel"
kver="$(ls "$work/kernel/lib/modules" | head -1)"
cp "$work/kernel/boot/vmlinuz-$kver" "$out/vmlinuz"

root="$work/initramfs"
mkdir -p "$root"/{bin,sbin,proc,sys,dev,host,results,modules,tmp}
cp /bin/busybox "$root/bin/busybox"
mods="can can-raw can-dev vcan virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci netfs fscache 9pnet 9pnet_virtio 9p"
order=""
for m in $mods; do
  f="$(find "$work/kernel/lib/modules/$kver" -name "$m.ko*" | head -1)"
  if [ -z "$f" ]; then continue; fi   # built into this kernel
  case "$f" in
    *.xz) xz -dc "$f" > "$root/modules/$m.ko" ;;
    *.zst) zstd -qdc "$f" > "$root/modules/$m.ko" ;;
    *) cp "$f" "$root/modules/$m.ko" ;;
  esac
  order="$order $m"
done
cat > "$root/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in $order; do insmod /modules/\$m.ko 2>/dev/null || true; done
mount -t 9p -o trans=virtio,version=9p2000.L,ro host /host || { echo "HIL: 9p mount failed"; poweroff -f; }
mount -t 9p -o trans=virtio,version=9p2000.L results /results || echo "HIL: no results share"
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys
mount -t devtmpfs dev /host/dev
mount -t tmpfs run /host/run 2>/dev/null || true
# The host's /tmp stays visible (a checkout under /tmp must run in the guest): the one writable
# folder is the results share, at /mnt (an empty folder on Debian), also the guest's TMPDIR.
mount --bind /results /host/mnt 2>/dev/null || echo "HIL: cannot bind the results share on /mnt"
mkdir -p /host/mnt/tmp 2>/dev/null || true
cmd="\$(cat /proc/cmdline | sed -n 's/.*hil_cmd=\([^ ]*\).*/\1/p')"
echo "HIL: kernel \$(uname -r) up, running \$cmd"
chroot /host /bin/sh -c "export TMPDIR=/mnt/tmp; ip link set lo up; ip link set lo multicast on; ip route add 239.0.0.0/8 dev lo; \$cmd"
echo "HIL: exit status \$?"
poweroff -f
INIT
chmod +x "$root/init"
( cd "$root" && find . | cpio -o -H newc 2>/dev/null | gzip -1 > "$out/initrd.gz" )
rm -rf "$work"
echo "[hil] VM image ready: kernel $kver, modules:$order"
