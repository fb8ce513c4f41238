#!/usr/bin/env python3
"""Summary of a geometry_family_ride.sh results folder (issue 15): per geometry and over the family.

usage: geometry_family_summary.py OUT_DIR [STATIC_MAX_PCT]

Reads OUT_DIR/geometry_<n>.json (full `polibot-sim validate`) and static_geometry_<n>.json (its
static run). Only geometries on which the simulator rests within STATIC_MAX_PCT (10) % of
Table 4.7 were run in full: the simulator's own parameters (belt pretension, arm travel stops)
were set on the shipped geometry, and on many others it does not rest near Table 4.7. Of those,
the ones that rest on all four road wheels (N3 at least 5 % of the side's load, the thesis's
baseline has n_cont = 4, section 4.2.2) are summarised apart: on the others W3 hangs and the
front arm is free.
Columns: RMS figures within +-35 % (of 16), the four unlocked / locked ratios, the static
deviation, the unlocked bump's pitch rate, the ditch's VA, the strips' VA (the thesis's
prototype-checked case), the unlocked bump's share with S3 at its top-out, N3 at rest.
"""
import glob
import json
import math
import os
import statistics
import sys


def fmt(v, spec):
    return format(v, spec) if isinstance(v, (int, float)) and math.isfinite(v) else "nan"


def load(out):
    rows = []
    paths = glob.glob(os.path.join(out, "geometry_*.json"))
    for p in sorted(paths, key=lambda p: int(p.rsplit("_", 1)[1].split(".")[0])):
        name = os.path.basename(p)[:-5]
        try:
            d = json.load(open(p))
        except (OSError, ValueError):
            continue
        try:  # the static run's rest loads (older JSON: the full run's, or none)
            loads = json.load(open(os.path.join(out, "static_" + name + ".json"))).get(
                "static_normal_load_n") or d.get("static_normal_load_n")
        except (OSError, ValueError):
            loads = d.get("static_normal_load_n")
        g, sc = d["goals"], d["scenarios"]
        nan = float("nan")
        s3 = [x["unlocked"] for x in d.get("spring_top_out", [])
              if x["scenario"] == "bump" and x["spring"] == "S3"]
        rows.append({
            "name": name, "within": g["rms_within_35_pct"], "static": g["static_max_deviation_pct"],
            "ratio": {x["scenario"]: x["ours"] if x["ours"] is not None else nan
                      for x in g["suspension_ratio"]},
            "bump_av_u": sc["bump"]["AV_deg_s_rms_unlocked"],
            "ditch_va": (sc["ditch"]["VA_rms_unlocked"], sc["ditch"]["VA_rms_locked"]),
            "strips": (sc["strips_0.1"]["VA_rms_unlocked"], sc["strips_0.2"]["VA_rms_unlocked"]),
            "s3_top": s3[0] if s3 else nan,
            "n3": loads[0] if loads and loads[0] is not None else nan,
            "four_down": bool(loads) and None not in loads and loads[0] >= 0.05 * sum(loads),
        })
    return rows


def summarise(label, rows):
    if not rows:
        print(f"  {label}: none")
        return
    ns = [x["within"] for x in rows]
    av = [x["bump_av_u"] for x in rows]
    right = sum(all(v < 1 for v in x["ratio"].values()) for x in rows)
    print(f"  {label}: {len(rows)}; within +-35 % min {min(ns)}, median {statistics.median(ns)}, "
          f"max {max(ns)} of 16; all four ratios below 1 in {right}; ditch ratio "
          f"{min(x['ratio']['ditch'] for x in rows):.2f}..{max(x['ratio']['ditch'] for x in rows):.2f};"
          f" unlocked bump AV {min(av):.1f}..{max(av):.1f} (median {statistics.median(av):.1f}) deg/s;"
          f" strips 0.1 m/s VA {min(x['strips'][0] for x in rows):.3f}.."
          f"{max(x['strips'][0] for x in rows):.3f}")


def main():
    out = sys.argv[1]
    static_max = float(sys.argv[2]) if len(sys.argv) > 2 else 10.0
    rows = load(out)
    print("geometry        within  bump   ditch  step   iso_f  static%  bumpAV_u  ditchVA u/l"
          "    strips VA .1/.2  S3top  N3rest")
    for x in rows:
        r = x["ratio"]
        print(f"{x['name']:15s} {x['within']:4d}   {fmt(r['bump'], '.2f')}  {fmt(r['ditch'], '5.2f')}"
              f"  {fmt(r['step'], '.2f')}  {fmt(r['iso_f'], '.2f')}  {fmt(x['static'], '6.1f')}"
              f"  {fmt(x['bump_av_u'], '8.2f')}  {fmt(x['ditch_va'][0], '.3f')}/{fmt(x['ditch_va'][1], '.3f')}"
              f"  {fmt(x['strips'][0], '.3f')}/{fmt(x['strips'][1], '.3f')}"
              f"  {fmt(x['s3_top'], '5.2f')}  {fmt(x['n3'], '6.0f')}")
    ok = [x for x in rows if x["static"] is not None and x["static"] <= static_max]
    n_static = len(glob.glob(os.path.join(out, "static_geometry_*.json")))
    print(f"{n_static} geometries rested, {len(rows)} within {static_max:g} % of Table 4.7 run in "
          f"full ({len(ok)} summarised)")
    summarise("all of those", ok)
    four = [x for x in ok if x["four_down"]]
    summarise("on four road wheels at rest", four)
    summarise("  of which S3 off its top-out (< 0.5 of the bump)",
              [x for x in four if x["s3_top"] < 0.5])
    summarise("W3 off the ground at rest", [x for x in ok if not x["four_down"]])


if __name__ == "__main__":
    main()
