#!/usr/bin/env bash
# Installs every Debian package and PyPI package the project needs. Idempotent:
# it does nothing (and needs no network) when everything is already there.
set -euo pipefail

DEBIAN_PACKAGES=(
  build-essential cmake ninja-build pkg-config clang-format
  libeigen3-dev libopencv-dev libgdal-dev gdal-bin
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev libjchart2d-java default-jdk-headless
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libbullet-dev libgtest-dev libgmock-dev
  libhypre-dev  # BoomerAMG, side by side with the planner's solver in polibot-bench-planner (issue 13)
  can-utils liblinear-dev liblinear-tools libyaml-cpp-dev
  qemu-system-x86 busybox-static cpio kmod xvfb imagemagick x11-utils
  graphviz   # dot: tools/docs/module_graph.sh renders docs/module_graph.png from CMake's --graphviz
  iproute2 util-linux python3-pip python3-venv
  zstd   # the demo's LCM log, compressed while written (tools/demo/zstd_logger.sh, issue 17)
  dpkg-dev file   # make package: CPack runs dpkg-shlibdeps for Depends
  python3-yaml python3-matplotlib slurm-wlm munge   # polibot-campaign and its Slurm test
  clang-14 libfuzzer-14-dev libclang-rt-14-dev
  ccache   # optional compile cache: CMake uses it when present (faster rebuilds, several work trees)
)
PYTHON_PACKAGES=(cantools python-can lizard)   # lizard: make lint (function length/complexity)

missing=()
for p in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "[deps] installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "[deps] Debian packages: all present"
fi

# The HIL test boots a stock Debian kernel inside qemu; the package is downloaded (not installed)
# into build/hil/kernel by tools/hil/make_vm.sh, so nothing here.

PY=${PYTHON:-python3}
for p in "${PYTHON_PACKAGES[@]}"; do
  mod=${p//-/_}; [ "$p" = "python-can" ] && mod=can
  if ! "$PY" -c "import $mod" 2>/dev/null; then
    echo "[deps] pip install $p"
    "$PY" -m pip install -q "$p" || "$PY" -m pip install -q --break-system-packages "$p"
  fi
done
echo "[deps] done"
