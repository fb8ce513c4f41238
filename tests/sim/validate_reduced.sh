#!/bin/sh
# Runs `polibot-sim validate --reduced` and checks the JSON report's structure: every thesis
# scenario present with the _unlocked/_locked/_thesis_unlocked/_thesis_locked keys and a
# positive realtime_factor; a PNG per scenario; and that the suspension lowers the vertical-acceleration RMS on the
# bump (the values themselves are reported, not asserted against the thesis); the output-rate and
# window-start sweeps; the goal summary (count within +-35 %, ratios, static deviation); and the
# per-figure verdicts (within / window / model) over the swept choices; the phase shares of the
# obstacle figures; --physics-dt bounds and --only.
set -eu
dir="$(mktemp -d "${TMPDIR:-/tmp}/polibot_sim_validate_XXXXXX")"
trap 'rm -rf "$dir"' EXIT
out="$dir/validate.json"
"$POLIBOT_BUILD_DIR/bin/polibot-sim" validate --json "$out" --reduced
# One PNG per scenario next to the JSON (issue 15 item 5).
for sc in static bump ditch step iso_f strips_0.1 strips_0.2; do
  test -s "$dir/validate_$sc.png" || { echo "missing $dir/validate_$sc.png"; exit 1; }
done
python3 - "$out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["realtime_factor"] > 0, d["realtime_factor"]
need = {"static": "theta_deg", "bump": "BA_m_s2_rms", "ditch": "VA_rms", "step": "VA_rms",
        "iso_f": "VA_rms", "strips_0.1": "VA_rms", "strips_0.2": "VA_rms"}
for sc, metric in need.items():
    s = d["scenarios"][sc]
    for suffix in ("_unlocked", "_locked", "_thesis_unlocked", "_thesis_locked"):
        assert metric + suffix in s, (sc, metric + suffix)
    assert s[metric + "_unlocked"] is not None, (sc, metric)
b = d["scenarios"]["bump"]
assert b["BA_m_s2_rms_unlocked"] < b["BA_m_s2_rms_locked"], b
# The physics step each scenario ran at, as its file declares it (the ride scenarios' converged
# 0.25 ms: sim/README.md "At the converged step").
import os, re
for sc in need:
    text = open(os.path.join(os.environ["POLIBOT_SOURCE_DIR"], "sim/scenarios", sc + ".yaml")).read()
    m = re.search(r"^physics_dt_s: ([0-9.e-]+)", text, re.M)
    assert d["physics_dt_s"][sc] == float(m.group(1) if m else 0.001), (sc, d["physics_dt_s"])
# The undocumented output rate and window start are swept; the rows of the values used are the
# main table's figures, and a velocity difference over 50 ms averages the step's landing impact,
# so its peak-to-peak at 20 Hz is below the one at 1000 Hz.
rows = d["window_sensitivity"]
def row(sc, metric, param, value=None, chosen=None):
    got = [r for r in rows if r["scenario"] == sc and r["metric"] == metric and r["parameter"] == param
           and (value is None or r["value"] == value) and (chosen is None or r["chosen"] == chosen)]
    assert len(got) == 1, (sc, metric, param, value, chosen, got)
    return got[0]
for sc, metric in (("bump", "BA_m_s2_rms"), ("ditch", "LA_rms"), ("step", "VA_rms"),
                   ("ditch", "VA_p2p"), ("iso_f", "VA_rms")):
    r = row(sc, metric, "output_rate_hz", chosen=True)
    assert r["value"] == 100, r
    for lk in ("unlocked", "locked"):
        assert r[lk] == d["scenarios"][sc][metric + "_" + lk], (r, lk)
for sc, metric in (("bump", "AV_deg_s_rms"), ("ditch", "VA_rms"), ("step", "VA_rms")):
    r = row(sc, metric, "window_lead_m", chosen=True)
    assert r["value"] > 0.3, r
    for lk in ("unlocked", "locked"):
        assert r[lk] == d["scenarios"][sc][metric + "_" + lk], (r, lk)
    assert row(sc, metric, "window_lead_m", value=0.1)["unlocked"] is not None
# The accelerations' frame: world (used, the table's figures) and the hull IMU's specific force;
# only translational accelerations have the row, and resolving gravity in the pitched hull moves
# the ditch's longitudinal RMS (the rover pitches over both edges).
for sc, metric in (("bump", "BA_m_s2_rms"), ("ditch", "VA_rms"), ("ditch", "LA_rms"),
                   ("step", "VA_rms"), ("iso_f", "VA_rms"), ("strips_0.1", "VA_rms")):
    r = row(sc, metric, "signal_frame", chosen=True)
    assert r["value"] == 0, r
    for lk in ("unlocked", "locked"):
        assert r[lk] == d["scenarios"][sc][metric + "_" + lk], (r, lk)
    assert row(sc, metric, "signal_frame", value=1)["locked"] is not None
for lk in ("unlocked", "locked"):
    assert row("ditch", "LA_rms", "signal_frame", value=1)[lk] != d["scenarios"]["ditch"]["LA_rms_" + lk]
assert not [r for r in rows if r["parameter"] == "signal_frame" and r["metric"] == "AV_deg_s_rms"]
# Where each obstacle figure's RMS comes from: five phases of the crossing per RMS figure of the
# bump, the ditch and the step, contiguous in x, their shares of the mean square summing to 1
# (the window starts before the obstacle and ends past it); none for the flat runs.
ph = d["phases"]
for sc in ("bump", "ditch", "step"):
    for metric in {m[:-len("_unlocked")] for m in d["scenarios"][sc] if m.endswith("_rms_unlocked")}:
        p = [r for r in ph if r["scenario"] == sc and r["metric"] == metric]
        assert [r["phase"] for r in p][0] == "approach" and p[-1]["phase"] == "out" and len(p) == 5, p
        assert all(p[i]["x1_m"] == p[i + 1]["x0_m"] for i in range(4)), p
        for lk in ("unlocked", "locked"):
            assert abs(sum(r[lk] for r in p) - 1.0) < 1e-5, (sc, metric, lk, p)  # JSON: 6 digits
            assert all(0.0 <= r[lk] <= 1.0 for r in p), p
assert not [r for r in ph if r["scenario"] in ("iso_f", "strips_0.1", "strips_0.2", "static")]
# How much each spring works (SpringTopOut): one share per spring and dynamic scenario, in 0..1;
# every scenario's bogie spring leaves its top-out at some point (the bump, the ditch and the step
# load the middle wheels), so the diagnostic is not a constant.
to = d["spring_top_out"]
dyn = [sc for sc in d["scenarios"] if sc != "static"]
assert sorted((r["scenario"], r["spring"]) for r in to) == sorted(
    (sc, s) for sc in dyn for s in ("S1", "S2", "S3")), to
assert all(r["unlocked"] is not None and 0.0 <= r["unlocked"] <= 1.0 for r in to), to
for sc in ("bump", "ditch", "step"):
    assert [r for r in to if r["scenario"] == sc and r["spring"] == "S1"][0]["unlocked"] < 1.0, to
# The rest loads N3..N6 of the static run: finite, none negative, and (one side) they carry about
# half the simulated vehicle's weight (total_mass_kg of the shipped params x 9.81 / 2; the arms
# and the belt tension are internal).
nl = d["static_normal_load_n"]
assert len(nl) == 4 and all(v is not None and v >= 0.0 for v in nl), nl
mass = float(re.search(r"^\s*total_mass_kg:\s*([0-9.eE+-]+)", open(os.path.join(
    os.environ["POLIBOT_SOURCE_DIR"], "sim/params/polibot_sim.yaml")).read(), re.M).group(1))
half = mass * 9.81 / 2
assert 0.9 * half < sum(nl) < 1.1 * half, (nl, half)
# The goal summary agrees with the figures it summarises (recomputed here from the scenarios).
g = d["goals"]
figs = [(s[k + "_" + lk], s[k + "_thesis_" + lk]) for sc in ("bump", "ditch", "step", "iso_f")
        for s in [d["scenarios"][sc]] for k in {m[:-len("_unlocked")] for m in s
        if m.endswith("_rms_unlocked")} for lk in ("unlocked", "locked")]
assert g["rms_figures"] == len(figs) == 16, (g, len(figs))
assert g["rms_within_35_pct"] == sum(abs(v - t) <= 0.35 * abs(t) for v, t in figs), g
st = d["scenarios"]["static"]
dev = max(abs(st[k] / st[k.replace("_unlocked", "_thesis_unlocked")] - 1) * 100
          for k in st if k.endswith("_unlocked") and "_thesis_" not in k)
assert abs(g["static_max_deviation_pct"] - dev) < 1e-3, (g, dev)
for r in g["suspension_ratio"]:
    s = d["scenarios"][r["scenario"]]
    assert abs(r["ours"] - s[r["metric"] + "_unlocked"] / s[r["metric"] + "_locked"]) < 1e-4, r
assert [r["scenario"] for r in g["suspension_ratio"]] == ["bump", "ditch", "step", "iso_f"], g
for lk in ("unlocked", "locked"):
    assert (row("step", "VA_p2p", "output_rate_hz", value=20)[lk] <
            row("step", "VA_p2p", "output_rate_hz", value=1000)[lk]), lk
# The per-figure verdicts (issue 15 item 3) recomputed from the main table and the sweeps: the
# range spans the figure and every swept choice of that metric; "window" means some swept choice
# (not the one used) is within +-35 % of the thesis and the one used is not; "model", none is.
figs = g["figures"]
assert len(figs) == 16, len(figs)
within = lambda v, t: abs(v - t) <= 0.35 * abs(t)
for f in figs:
    s = d["scenarios"][f["scenario"]]
    assert f["ours"] == s[f["metric"] + "_" + f["mode"]], f
    assert f["thesis"] == s[f["metric"] + "_thesis_" + f["mode"]], f
    swept = [r[f["mode"]] for r in rows if r["scenario"] == f["scenario"]
             and r["metric"] == f["metric"] and not r["chosen"]]
    assert swept, f
    assert abs(f["lowest"] - min(swept + [f["ours"]])) < 1e-9 * max(1, abs(f["lowest"])), f
    assert abs(f["highest"] - max(swept + [f["ours"]])) < 1e-9 * max(1, abs(f["highest"])), f
    want = ("within" if within(f["ours"], f["thesis"]) else
            "window" if any(within(v, f["thesis"]) for v in swept) else "model")
    assert f["verdict"] == want, (f, want)
v = g["figure_verdicts"]
assert v["within"] == g["rms_within_35_pct"], (v, g)
assert v["within"] + v["window"] + v["model"] == 16, v
for r in g["suspension_ratio"]:
    assert r["lowest"] <= r["ours"] <= r["highest"], r
# One choice applied to every figure it has a row for, the others as used.
assert g["choices"], g
for c in g["choices"]:
    n = 0
    for f in figs:
        got = [r[f["mode"]] for r in rows if r["scenario"] == f["scenario"] and
               r["metric"] == f["metric"] and r["parameter"] == c["parameter"] and
               r["value"] == c["value"]]
        n += within(got[0] if got else f["ours"], f["thesis"])
    assert c["within"] == n, (c, n)
print("validate --reduced OK, RTF", d["realtime_factor"])
PY
# An absurd physics step is refused before anything runs, with the flag named, and no report.
bad="$dir/bad.json"
if "$POLIBOT_BUILD_DIR/bin/polibot-sim" validate --json "$bad" --reduced --physics-dt 0.5 \
  2>"$dir/bad.err"; then
  echo "--physics-dt 0.5 accepted"; exit 1
fi
grep -q -- "--physics-dt" "$dir/bad.err" || { echo "no --physics-dt in: $(cat "$dir/bad.err")"; exit 1; }
test ! -e "$bad" || { echo "$bad written"; exit 1; }
# --only: the named scenarios alone; an unknown name is refused before anything runs.
"$POLIBOT_BUILD_DIR/bin/polibot-sim" validate --json "$dir/static.json" --no-png --only static >/dev/null
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert list(j['scenarios']) == ['static'] \
  and list(j['physics_dt_s']) == ['static'], j" "$dir/static.json"
if "$POLIBOT_BUILD_DIR/bin/polibot-sim" validate --json "$bad" --only static,bumpx 2>"$dir/bad.err"; then
  echo "--only bumpx accepted"; exit 1
fi
grep -q "unknown scenario 'bumpx'" "$dir/bad.err" || { echo "no name in: $(cat "$dir/bad.err")"; exit 1; }
test ! -e "$bad" || { echo "$bad written"; exit 1; }
