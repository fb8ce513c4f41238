#!/usr/bin/env bash
# A real single-node Slurm (Debian's slurm-wlm + munge: munged, slurmctld and slurmd started here
# in a temporary folder on free ports, stopped by PID at the end) runs a small campaign through
# `polibot-campaign run --backend slurm`: 4 lockstep runs as one `sbatch --array` job, two of them
# with an invalid planner speed. Checks: the good runs finish with summaries byte-identical to the
# same runs on the local backend; the bad runs are recorded as failed with their reason after one
# retry (a second array job); the report aggregates all four. Exit 77 (ctest SKIP) with the reason
# when the daemons cannot be started here.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/slurm_lib.sh"
T="$(mktemp -d /tmp/polibot_slurm_test.XXXXXX)"; chmod 755 "$T"  # munged (user munge) must reach its folder
trap 'slurm_stop; rm -rf "$T"' EXIT
# Not in a $(...) subshell: slurm_start exports SLURM_CONF and records the daemons' PIDs here.
set +e; slurm_start "$T/slurm" 2> "$T/why"; rc=$?; set -e
if [ $rc != 0 ]; then echo "SKIP: cannot start a single-node Slurm here: $(cat "$T/why")"; exit 77; fi
echo "[slurm-test] single-node Slurm up: $(sinfo -h -o '%P %a %D %t %N')"

mkdir -p "$T/campaign"
cat > "$T/campaign/slurm_small.yaml" <<YAML
name: slurm_small
parameters:
  map_seed: [31191, 5]
  planner.drive.max_speed_m_s: [0.4, -1.0]
seeds: [1]
timeout_sim_s: 10
limits: {time_s: 240, mem: 1G}
slurm: {retries: 1, poll_s: 1}
YAML
PC="$B/bin/polibot-campaign"
t0=$(date +%s.%N)
"$PC" --build-dir "$B" run "$T/campaign/slurm_small.yaml" --out "$T/out_slurm" --backend slurm
echo "[slurm-test] slurm backend took $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s"
"$PC" --build-dir "$B" run "$T/campaign/slurm_small.yaml" --out "$T/out_local" --workers 2 >/dev/null
"$PC" report "$T/out_slurm"
/usr/bin/python3 - "$T/out_slurm" "$T/out_local" <<'PY'
import glob, json, os, sys
slurm, local = sys.argv[1:3]
runs = json.load(open(os.path.join(slurm, "runs.json")))["runs"]
assert len(runs) == 4, runs
fail = []
for r in runs:
    st = json.load(open(os.path.join(slurm, "runs", r["id"], "status.json")))
    bad = r["params"]["planner.drive.max_speed_m_s"] < 0
    if bad:
        if st["state"] != "failed" or st["attempts"] != 2 or "exited with 2" not in st["reason"]:
            fail.append(f"{r['id']}: expected a failure after one retry, got {st}")
        continue
    if st["state"] != "done":
        fail.append(f"{r['id']}: {st}")
        continue
    a = open(os.path.join(slurm, "runs", r["id"], "summary.json"), "rb").read()
    b = open(os.path.join(local, "runs", r["id"], "summary.json"), "rb").read()
    if a != b:
        fail.append(f"{r['id']}: Slurm and local summaries differ")
tasks = glob.glob(os.path.join(slurm, "slurm", "task_*_*.out"))
if len(tasks) != 6:  # 4 tasks in the first array, the 2 failed ones again in the retry array
    fail.append(f"expected 6 Slurm task outputs, found {len(tasks)}")
rep = json.load(open(os.path.join(slurm, "campaign.json")))
if rep["finished"] != 2 or sum(rep["failure_reasons"].values()) != 2:
    fail.append(f"report: finished {rep['finished']}, failures {rep['failure_reasons']}")
if not os.path.exists(os.path.join(slurm, "campaign.png")):
    fail.append("no campaign.png")
if fail:
    print("FAIL:\n  " + "\n  ".join(fail))
    sys.exit(1)
print("[slurm-test] PASS: 2 runs done (= local backend, byte for byte), 2 failed with reason after a retry")
PY
