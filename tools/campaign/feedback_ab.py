#!/usr/bin/env python3
"""Terrain feedback A/B (issue 19) in one command: the campaign terrain_feedback_ab (mars_hidden_sand,
replan.terrain_feedback true/false x seeds, deterministic lockstep runs through polibot-campaign),
then the side-by-side table of what each run cost, from each run's summary.json (the demo
monitor: simulator truth and the motor energy it integrates from the run's candump).

  tools/campaign/feedback_ab.py --build-dir build --out DIR [--seeds 1 2 3 4] [--workers 2]
                                [--timeout-sim S] [--scenario FILE] [--campaign FILE_OR_NAME]
                                [--report-only]

--campaign: the A/B's campaign file (default terrain_feedback_ab, shipped); a name without a
folder is looked up as NAME.yaml in tools/campaign/campaigns/, then in share/polibot/campaigns/
of the build. It must vary planner.replan.terrain_feedback over true and false. A scenario that
brings its site (planner_params) runs with its own planner parameters unless the campaign sets
files.planner (polibot-campaign).

Writes DIR/ab.json and DIR/ab.md (the table; also printed). Exit code 0 when every run finished,
1 when a run failed (its reason is in the table), 2 on bad usage. Whether the goal of the issue is
met (feedback: less time and energy on every seed, no stuck run) is printed, not the exit code.
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.realpath(__file__))
COLUMNS = [  # (key, header, format)
    ("goal_reached", "goal", "{}"), ("time_s", "time to goal [s]", "{:.1f}"),
    ("distance_m", "distance [m]", "{:.1f}"), ("sand_m", "on sand [m]", "{:.1f}"),
    ("mean_sinkage_mm", "mean sinkage [mm]", "{:.2f}"),
    ("peak_sinkage_mm", "peak sinkage [mm]", "{:.2f}"),
    ("mean_slip", "mean track slip", "{:.3f}"), ("peak_slip", "peak track slip", "{:.3f}"),
    ("energy_kj", "motor energy [kJ]", "{:.2f}"), ("stuck", "stuck", "{}"),
    ("replans", "replans", "{}")]


def find_campaign_tool(build):
    for cand in (os.path.join(build, "bin", "polibot-campaign"), os.path.join(HERE, "polibot_campaign.py")):
        if os.path.exists(cand):
            return cand
    raise SystemExit(f"feedback_ab: polibot-campaign not found in {build}/bin")


def find_campaign(name, build):
    """A campaign file: an existing path as given, else NAME(.yaml) in the source tree's
    campaigns/ or the build's (or install's) share/polibot/campaigns/."""
    if os.path.isfile(name):
        return os.path.realpath(name)
    if os.sep not in name:
        file = name if name.endswith(".yaml") else name + ".yaml"
        for d in (os.path.join(HERE, "campaigns"),
                  os.path.join(build, "share", "polibot", "campaigns")):
            if os.path.isfile(os.path.join(d, file)):
                return os.path.join(d, file)
    raise SystemExit(f"feedback_ab: campaign {name} not found (a file, or a name in "
                     f"{os.path.join(HERE, 'campaigns')} or {build}/share/polibot/campaigns)")


def write_campaign(args):
    """The campaign with this A/B's seeds (and timeout, scenario) in DIR. Its files: that exist
    relative to the original campaign's folder are made absolute (the copy lives elsewhere)."""
    import yaml
    src = find_campaign(args.campaign, args.build_dir)
    with open(src) as f:
        c = yaml.safe_load(f)
    if not isinstance(c, dict):
        raise SystemExit(f"feedback_ab: {src}: not a campaign (a mapping)")
    files = c.setdefault("files", {})
    for key, rel in list(files.items()):
        cand = os.path.join(os.path.dirname(src), str(rel))
        if not os.path.isabs(str(rel)) and os.path.exists(cand):
            files[key] = os.path.realpath(cand)
    c["seeds"] = [int(s) for s in args.seeds]
    if args.timeout_sim:
        c["timeout_sim_s"] = float(args.timeout_sim)
    if args.scenario:
        files["scenario"] = os.path.abspath(args.scenario)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, os.path.basename(src))
    with open(path, "w") as f:
        yaml.safe_dump(c, f, sort_keys=False)
    return path


def row_of(run_dir):
    with open(os.path.join(run_dir, "params.json")) as f:
        params = json.load(f)["params"]
    row = {"seed": params["seed"], "feedback": bool(params["planner.replan.terrain_feedback"])}
    status_path = os.path.join(run_dir, "status.json")
    status = json.load(open(status_path)) if os.path.exists(status_path) else {"state": "missing"}
    sp = os.path.join(run_dir, "summary.json")
    if status.get("state") != "done" or not os.path.exists(sp):
        row["failed"] = status.get("reason") or status.get("state")
        return row
    with open(sp) as f:
        s = json.load(f)
    tt, en = s.get("terrain_truth", {}), s.get("motor_energy", {})
    row.update({
        "goal_reached": bool(s.get("goal_reached")),
        "time_s": s.get("sim_time_s"), "distance_m": s.get("distance_travelled_m"),
        "sand_m": tt.get("metres_on_sand"),
        "mean_sinkage_mm": 1e3 * tt.get("mean_sinkage_m", float("nan")),
        "peak_sinkage_mm": 1e3 * tt.get("peak_sinkage_m", float("nan")),
        "mean_slip": tt.get("mean_track_slip"), "peak_slip": tt.get("peak_track_slip"),
        "energy_kj": en.get("joules", float("nan")) / 1e3 if en else float("nan"),
        "stuck": bool(tt.get("stuck", True)), "replans": s.get("replans"),
        "terrain_replans": sum(1 for e in s.get("replan_events", [])
                               if e.get("detail", "").startswith("terrain"))})
    return row


def fmt(v, f):
    if v is None:
        return "-"
    try:
        return f.format(v)
    except (ValueError, TypeError):
        return str(v)


def table(rows):
    head = "| seed | feedback | " + " | ".join(h for _, h, _ in COLUMNS) + " |"
    lines = [head, "|" + "---|" * (len(COLUMNS) + 2)]
    for r in sorted(rows, key=lambda r: (r["seed"], not r["feedback"])):
        cells = [str(r["seed"]), "on" if r["feedback"] else "off"]
        if "failed" in r:
            cells += [f"run failed: {r['failed']}"] + [""] * (len(COLUMNS) - 1)
        else:
            cells += [fmt(r.get(k), f) for k, _, f in COLUMNS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def verdict(rows):
    by_seed = {}
    for r in rows:
        by_seed.setdefault(r["seed"], {})["on" if r["feedback"] else "off"] = r
    out, all_ok = [], bool(by_seed)  # no finished pair is no evidence: not met
    if not by_seed:
        out.append("no finished run to compare")
    for seed in sorted(by_seed):
        on, off = by_seed[seed].get("on"), by_seed[seed].get("off")
        if not on or not off or "failed" in on or "failed" in off:
            out.append(f"seed {seed}: incomplete")
            all_ok = False
            continue
        dt, de = on["time_s"] - off["time_s"], on["energy_kj"] - off["energy_kj"]
        ok = dt < 0 and de < 0 and not on["stuck"]
        all_ok &= ok
        out.append(f"seed {seed}: feedback {'-' if dt < 0 else '+'}{abs(dt):.1f} s, "
                   f"{'-' if de < 0 else '+'}{abs(de):.2f} kJ, sand {on['sand_m']:.1f} vs "
                   f"{off['sand_m']:.1f} m, stuck {on['stuck']}/{off['stuck']} (on/off): "
                   f"{'goal met' if ok else 'goal missed'}")
    out.append("issue 19 goal (less time and energy with feedback on every seed, no stuck run): "
               + ("met" if all_ok else "NOT met"))
    return out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build-dir", default="build")
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", nargs="+", default=["1", "2", "3", "4"])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timeout-sim", type=float, default=0)
    ap.add_argument("--scenario", default="")
    ap.add_argument("--campaign", default="terrain_feedback_ab",
                    help="campaign file or name (default: the shipped terrain_feedback_ab)")
    ap.add_argument("--report-only", action="store_true", help="only the table of DIR")
    args = ap.parse_args(argv)
    tool = find_campaign_tool(args.build_dir)
    if not args.report_only:
        camp = write_campaign(args)
        cmd = [tool, "--build-dir", args.build_dir, "run", camp, "--out", args.out,
               "--workers", str(args.workers)]
        if tool.endswith(".py"):
            cmd = [sys.executable] + cmd
        print("[ab]", " ".join(cmd), flush=True)
        subprocess.run(cmd)  # failed runs are recorded per run and shown in the table
    runs = os.path.join(args.out, "runs")
    if not os.path.isdir(runs):
        print(f"feedback_ab: no runs in {args.out}", file=sys.stderr)
        return 2
    rows = [row_of(os.path.join(runs, d)) for d in sorted(os.listdir(runs))
            if os.path.exists(os.path.join(runs, d, "params.json"))]
    md = table(rows)
    lines = verdict(rows)
    with open(os.path.join(args.out, "ab.json"), "w") as f:
        json.dump({"rows": rows, "verdict": lines}, f, indent=1, sort_keys=True)
    with open(os.path.join(args.out, "ab.md"), "w") as f:
        f.write(md + "\n\n" + "\n".join(lines) + "\n")
    print(md)
    print("\n".join(lines))
    return 1 if any("failed" in r for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
