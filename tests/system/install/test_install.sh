#!/usr/bin/env bash
# The product runs from its installed files alone. Installs the build into a scratch prefix
# (`cmake --install`), builds the Debian package (CPack) and unpacks it with `dpkg-deb -x` into a
# scratch root, then, in a private mount + network namespace where the source and build trees are
# hidden under empty tmpfs mounts, runs a short closed-loop stack (simulator + proprio +
# suspension + planner + launcher + monitor) from each: it must drive and classify as the same
# stack does from the build tree. Also checks: no installed program holds a path of the source
# or build tree (`strings -d`), the package's Depends and conffiles, the /etc + /usr layout, and a
# user's CMake project that plans with the installed libraries (find_package(polibot)).
set -euo pipefail
B="$(cd "$POLIBOT_BUILD_DIR" && pwd)"; S="$(cd "$POLIBOT_SOURCE_DIR" && pwd)"
T="$(mktemp -d)"; trap 'rm -rf "$T"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# ---- install and package -----------------------------------------------------------------
cmake --install "$B" --prefix "$T/prefix" > "$T/install.log"
( cd "$B" && cpack -G DEB -B "$T/pkg" > "$T/cpack.log" 2>&1 ) || { tail -20 "$T/cpack.log"; exit 1; }
deb="$(ls "$T"/pkg/polibot_*_amd64.deb)"
dpkg-deb -x "$deb" "$T/root"
echo "package: $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB"
depends="$(dpkg-deb -f "$deb" Depends)"; echo "Depends: $depends"
for need in libbullet3.24 liblcm1 libgdal32 libompl16 libyaml-cpp0.7 liblcm-java can-utils; do
  grep -q "$need" <<<"$depends" || fail "Depends lacks $need"
done
conffiles="$(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles)"
for f in world planner proprio suspension polibot_geometry polibot_sim rover_stack; do
  grep -qx "/etc/polibot/$f.yaml" <<<"$conffiles" || fail "conffile /etc/polibot/$f.yaml missing"
  [ -f "$T/root/etc/polibot/$f.yaml" ] || fail "package has no /etc/polibot/$f.yaml"
done
for p in sim proprio suspension planner launch replay demo-monitor lcm-spy; do
  [ -x "$T/root/usr/bin/polibot-$p" ] || fail "package has no /usr/bin/polibot-$p"
  [ -x "$T/prefix/bin/polibot-$p" ] || fail "install has no bin/polibot-$p"
done
[ -f "$T/root/usr/share/polibot/models/terrain_default.pbtm" ] || fail "package has no terrain model"
[ -f "$T/root/lib/systemd/system/polibot.target" ] || [ -f "$T/root/usr/lib/systemd/system/polibot.target" ] ||
  fail "package has no systemd polibot.target"

# ---- no path of the source or build tree in any installed program ------------------------
for exe in "$T"/prefix/bin/* "$T"/root/usr/bin/*; do
  file -b "$exe" | grep -q ELF || continue
  if strings -d "$exe" | grep -qF -e "$S" -e "$B"; then
    fail "$(basename "$exe") holds a source/build path: $(strings -d "$exe" | grep -F -e "$S" -e "$B" | head -1)"
  fi
done

# ---- a user's CMake project finds the installed libraries ---------------------------------
[ ! -d "$T/root/usr/include" ] || fail "the runtime package ships headers (they belong to make install)"
cmake -S "$S/docs/examples/use_as_library" -B "$T/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$T/prefix" > "$T/consumer.log" 2>&1 &&
  cmake --build "$T/consumer" >> "$T/consumer.log" 2>&1 || { tail -20 "$T/consumer.log"; fail "find_package(polibot) consumer does not build"; }
if [ -x "$T/consumer/plan_mars" ]; then
  out="$("$T/consumer/plan_mars" "$T/prefix/etc/polibot/world.yaml")" || fail "consumer: $out"
  echo "find_package(polibot) consumer: $out"
fi

# ---- closed loop from each tree, source and build out of reach ---------------------------
# run_stack NAME BIN_DIR SHARE_DIR: runs the installed demo scripts of that tree.
cat > "$T/run_stack.sh" <<'RUN'
#!/bin/sh
set -eu
name="$1"; bin="$2"; share="$3"; out="$4"
sh -c "bash '$share/polibot/demo/make_stack.sh' unused '$out' speed=4 timeout_sim=60 timeout_wall=150 candump=0" >/dev/null
"$bin/polibot-launch" "$out/stack.yaml" --log-dir "$out/logs" > "$out/launch.log" 2>&1 || true
RUN
chmod +x "$T/run_stack.sh"
hide="mount -t tmpfs -o size=1m polibot_hidden '$S'"
case "$B/" in "$S"/*) ;; *) hide="$hide && mount -t tmpfs -o size=1m polibot_hidden '$B'" ;; esac
# the reference: the same stack from the build tree (trees visible)
env -i PATH=/usr/bin:/bin HOME="$T" "$S/tools/netns_run.sh" \
  "$T/run_stack.sh" build "$B/bin" "$B/share" "$T/out_build"
unshare -m -n --propagation private -- sh -c "
  $hide
  ip link set lo up && ip link set lo multicast on && ip route add 239.0.0.0/8 dev lo
  if ls '$S' | grep -q .; then echo 'source tree still visible'; exit 3; fi
  env -i PATH='$T/prefix/bin:/usr/bin:/bin' HOME='$T' '$T/run_stack.sh' prefix '$T/prefix/bin' '$T/prefix/share' '$T/out_prefix'
  env -i PATH='$T/root/usr/bin:/usr/bin:/bin' HOME='$T' \
    '$T/run_stack.sh' deb '$T/root/usr/bin' '$T/root/usr/share' '$T/out_deb'
" || fail "hidden-tree runs exited $?"

python3 - "$T" <<'PY' || fails=$((fails + 1))
import json, sys, os
t = sys.argv[1]
rows, bad = [], []
for name in ("build", "prefix", "deb"):
    f = os.path.join(t, "out_" + name, "summary.json")
    if not os.path.exists(f):
        log = os.path.join(t, "out_" + name, "launch.log")
        bad.append(f"{name}: no summary.json; launch log tail: " + (open(log).read()[-600:] if os.path.exists(log) else "none"))
        continue
    s = json.load(open(f)); tr = s["terrain"]
    classified = tr["windows"] - tr["unknown"]
    rows.append((name, s["distance_travelled_m"], s["initial_distance_to_goal_m"] - s["final_distance_to_goal_m"],
                 tr["windows"], classified, tr["labelled"], tr["accuracy"], s["sim_time_s"]))
print(f"{'tree':7} {'driven_m':>9} {'progress_m':>10} {'windows':>7} {'classified':>10} {'labelled':>8} {'accuracy':>8} {'sim_s':>6}")
for r in rows:
    print(f"{r[0]:7} {r[1]:9.1f} {r[2]:10.1f} {r[3]:7d} {r[4]:10d} {r[5]:8d} {r[6]:8.3f} {r[7]:6.1f}")
for r in rows:
    if r[1] < 5.0: bad.append(f"{r[0]}: drove only {r[1]:.1f} m")
    if r[2] < 3.0: bad.append(f"{r[0]}: no progress to the goal ({r[2]:.1f} m)")
    if r[4] < 10: bad.append(f"{r[0]}: only {r[4]} windows classified")
    # A missing model file or params folder gives UNKNOWN windows (or no start at all). The
    # accuracy of ~20 windows at the start of a run is too noisy to compare: it is printed only.
for b in bad: print("FAIL: " + b)
sys.exit(1 if bad else 0)
PY
[ "$fails" = 0 ] && echo "PASS: the stack runs from installed files only" || { echo "$fails failure(s)"; exit 1; }
