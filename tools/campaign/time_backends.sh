#!/usr/bin/env bash
# Wall time of one campaign (default campaigns/timing40.yaml: 40 runs of 30 s simulated time) on
# the local backend with 1 and 2 workers and through a private single-node Slurm (the system
# test's set-up, tests/system/slurm/slurm_lib.sh; skipped with the reason where it cannot start).
#   time_backends.sh BUILD_DIR OUT_DIR [CAMPAIGN.yaml]   -> OUT_DIR/backend_times.json
set -euo pipefail
B="$(cd "$1" && pwd)"; mkdir -p "$2"; OUT="$(cd "$2" && pwd)"
S="$(cd "$(dirname "$0")/../.." && pwd)"
CAMP="${3:-$S/tools/campaign/campaigns/timing40.yaml}"
PC="$B/bin/polibot-campaign"
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.1f", b-a}'; }
results=()
for w in 1 2; do
  rm -rf "$OUT/local_$w"
  t0=$(now); "$PC" --build-dir "$B" run "$CAMP" --out "$OUT/local_$w" --workers $w | tail -1
  t=$(secs "$t0" "$(now)"); echo "[time_backends] local, $w worker(s): $t s"
  results+=("\"local_$w\": $t")
done
chmod 755 "$OUT"
source "$S/tests/system/slurm/slurm_lib.sh"
trap slurm_stop EXIT
if slurm_start "$OUT/slurm_daemons" 2> "$OUT/slurm_why"; then
  rm -rf "$OUT/slurm"
  t0=$(now); "$PC" --build-dir "$B" run "$CAMP" --out "$OUT/slurm" --backend slurm | tail -1
  t=$(secs "$t0" "$(now)"); echo "[time_backends] slurm (1 node, $(nproc) CPUs): $t s"
  results+=("\"slurm\": $t")
  same=$(cd "$OUT" && for d in local_1/runs/*/; do cmp -s "$d/summary.json" "slurm/runs/$(basename "$d")/summary.json" && echo x; done | wc -l)
  echo "[time_backends] summaries identical between local (1 worker) and Slurm: $same of $(ls "$OUT/local_1/runs" | wc -l)"
  results+=("\"slurm_summaries_identical_to_local\": $same")
else
  echo "[time_backends] Slurm skipped: $(cat "$OUT/slurm_why")"
fi
same=$(cd "$OUT" && for d in local_1/runs/*/; do cmp -s "$d/summary.json" "local_2/runs/$(basename "$d")/summary.json" && echo x; done | wc -l)
echo "[time_backends] summaries identical between 1 and 2 workers: $same of $(ls "$OUT/local_1/runs" | wc -l)"
results+=("\"local_summaries_identical_1_vs_2\": $same" "\"runs\": $(ls "$OUT/local_1/runs" | wc -l)")
(IFS=,; echo "{${results[*]}}") > "$OUT/backend_times.json"
cat "$OUT/backend_times.json"
