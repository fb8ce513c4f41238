#!/usr/bin/python3
"""polibot-campaign: many closed-loop runs from one campaign file, locally or on Slurm, one report.

  polibot-campaign plan   CAMPAIGN.yaml --out DIR             expand the runs (DIR/runs.json)
  polibot-campaign run    CAMPAIGN.yaml --out DIR [--backend local|slurm] [--workers N]
                          [--only RUN_ID ...] [--no-wait]     run what is not finished yet
  polibot-campaign status DIR                                 progress (done / failed / to do)
  polibot-campaign report DIR                                 DIR/campaign.json + DIR/campaign.png
  polibot-campaign manifest DIR                               DIR/manifest.txt for polibot-terrain
  polibot-campaign run-one DIR RUN_ID                         one run (what every backend calls)
  polibot-campaign run-task DIR --list FILE --index I         one Slurm array task
  polibot-campaign params FILE [--get KEY.PATH]               a parameter file with its `base:`
                          chain merged (as the processes read it), as YAML; --get: one value
                          (JSON, a string as is)

Common options: --build-dir B (the tree with bin/, etc/polibot/ and share/polibot/: a build tree
or an install prefix; default: the folder above this program). Base files come from there: the
process parameter files and world.yaml from etc/polibot (or $POLIBOT_CONFIG_DIR), scenarios from
share/polibot/scenarios (or $POLIBOT_SHARE_DIR). --source-dir S is needed only by `engine: stack`
(tools/netns_run.sh); default: the source tree of the build's CMake cache, if any.

A run is one row of DIR/runs.json: a run id (hash of its parameters, so reruns and a grown sample
keep their ids), its parameters, and its files in DIR/runs/<id>/. A run is finished when its
status.json says "done"; `run` skips finished runs (resumable), runs failed or missing ones, and
records a failure (exit code, time limit, Slurm state, last lines of the log) in status.json
without stopping the campaign. Backends use existing engines: a bounded process pool (local) or
`sbatch --array` over the shared results folder with `squeue`/`scontrol` for progress (slurm).
"""
import argparse
import concurrent.futures
import hashlib
import itertools
import json
import math
import os
import random
import shutil
import subprocess
import sys
import threading
import time

import yaml

HERE = os.path.dirname(os.path.realpath(__file__))
# Installed as <build>/bin/polibot-campaign (or PREFIX/bin): the build dir is its parent.
DEFAULT_BUILD = os.path.dirname(HERE) if os.path.basename(HERE) == "bin" else None

ENGINES = ("lockstep", "stack", "command")
FILE_KEYS = ("scenario", "sim", "proprio", "suspension", "planner", "world")
# Base files: (folder kind, name) in the build/install layout (polibot/core/resources.hpp).
DEFAULT_FILES = {
    "scenario": ("share", "scenarios/mars_default.yaml"),
    "sim": ("config", "polibot_sim.yaml"),
    "proprio": ("config", "proprio.yaml"),
    "suspension": ("config", "suspension.yaml"),
    "planner": ("config", "planner.yaml"),
    "world": ("config", "world.yaml"),
}


class CampaignError(Exception):
    """Bad campaign file or folder: printed as a clear message, exit code 2."""


# ----------------------------------------------------------------------------------------------
# Locations


def find_source_dir(build_dir, given):
    """The source tree (only `engine: stack` needs it, for tools/netns_run.sh); None if unknown."""
    if given:
        return os.path.realpath(given)
    if os.environ.get("POLIBOT_SOURCE_DIR"):
        return os.path.realpath(os.environ["POLIBOT_SOURCE_DIR"])
    cache = os.path.join(build_dir, "CMakeCache.txt")
    if os.path.exists(cache):
        with open(cache) as f:
            for line in f:
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    return line.split("=", 1)[1].strip()
    return None


def layout_dir(kind):
    """etc/polibot (config) or share/polibot (share) of the build tree or install prefix."""
    env = os.environ.get("POLIBOT_CONFIG_DIR" if kind == "config" else "POLIBOT_SHARE_DIR")
    if env:
        return env
    if kind == "config":
        for cand in (os.path.join(BUILD, "etc", "polibot"), "/etc/polibot"):
            if os.path.isdir(cand):
                return cand
        raise CampaignError(f"no config folder ({BUILD}/etc/polibot, /etc/polibot)")
    cand = os.path.join(BUILD, "share", "polibot")
    if not os.path.isdir(cand):
        raise CampaignError(f"no share folder {cand}")
    return cand


def locations(args):
    build = os.path.realpath(args.build_dir or DEFAULT_BUILD or "build")
    if not os.path.isdir(os.path.join(build, "bin")):
        raise CampaignError(f"{build}/bin does not exist: give --build-dir")
    return build, find_source_dir(build, args.source_dir)


# ----------------------------------------------------------------------------------------------
# Campaign file -> runs


def load_mapping(path, not_a_mapping="not a mapping"):
    """A YAML file whose top level is a mapping; CampaignError naming the file otherwise."""
    try:
        with open(path) as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise CampaignError(f"{path}: {e}")
    if not isinstance(doc, dict):
        raise CampaignError(f"{path}: {not_a_mapping}")
    return doc


def load_campaign(path):
    c = load_mapping(path)
    known = {"name", "engine", "description", "files", "parameters", "sample", "sample_seed",
             "seeds", "timeout_sim_s", "limits", "logs", "stack", "command", "slurm",
             "success_key"}
    for k in c:
        if k not in known:
            raise CampaignError(f"{path}: unknown key '{k}' (known: {', '.join(sorted(known))})")
    c.setdefault("name", os.path.splitext(os.path.basename(path))[0])
    c.setdefault("engine", "lockstep")
    if c["engine"] not in ENGINES:
        raise CampaignError(f"{path}: engine must be one of {ENGINES}, not '{c['engine']}'")
    if c["engine"] == "command" and not isinstance(c.get("command"), list):
        raise CampaignError(f"{path}: engine 'command' needs command: [program, args...]")
    c.setdefault("parameters", {})
    c.setdefault("files", {})
    c.setdefault("seeds", [1])
    c.setdefault("timeout_sim_s", 900)
    c.setdefault("limits", {})
    c.setdefault("logs", [])
    c.setdefault("slurm", {})
    c.setdefault("success_key", "goal_reached")
    for k in c["files"]:
        if k not in FILE_KEYS:
            raise CampaignError(f"{path}: files: unknown '{k}' (known: {', '.join(FILE_KEYS)})")
    if not isinstance(c["seeds"], list) or not c["seeds"]:
        raise CampaignError(f"{path}: seeds must be a non-empty list")
    c["_dir"] = os.path.dirname(os.path.realpath(path))
    return c


def draw(spec, rng, name):
    """One value of a random parameter: {uniform: [a, b]}, {randint: [a, b]}, {choice: [...]}."""
    (kind, arg), = spec.items()
    try:
        if kind == "uniform":
            return rng.uniform(float(arg[0]), float(arg[1]))
        if kind == "randint":
            return rng.randint(int(arg[0]), int(arg[1]))
        if kind == "choice":
            return rng.choice(list(arg))
    except (TypeError, ValueError, IndexError) as e:
        raise CampaignError(f"parameter {name}: bad {kind} arguments {arg!r} ({e})")
    raise CampaignError(f"parameter {name}: unknown distribution '{kind}' "
                        f"(uniform, randint, choice)")


def expand_runs(c):
    """Grid (lists) x random sample (distributions, `sample` draws, seeded) x seeds."""
    grid, rand = {}, {}
    for name, spec in c["parameters"].items():
        if isinstance(spec, list):
            grid[name] = spec
        elif isinstance(spec, dict) and len(spec) == 1:
            rand[name] = spec
        else:
            grid[name] = [spec]
    n_sample = int(c.get("sample", 1 if not rand else 0))
    if rand and n_sample <= 0:
        raise CampaignError("random parameters need sample: N (number of draws)")
    rng = random.Random(int(c.get("sample_seed", 1)))
    draws = []
    for _ in range(max(n_sample, 1)):
        draws.append({k: draw(v, rng, k) for k, v in sorted(rand.items())})
    names = sorted(grid)
    runs, seen = [], set()
    for d in draws:
        for combo in itertools.product(*(grid[n] for n in names)):
            for seed in c["seeds"]:
                p = dict(d)
                p.update(dict(zip(names, combo)))
                p["seed"] = seed
                rid = "r-" + hashlib.sha1(
                    json.dumps(p, sort_keys=True).encode()).hexdigest()[:10]
                if rid in seen:
                    continue
                seen.add(rid)
                runs.append({"id": rid, "index": len(runs), "params": p})
    return runs


# ----------------------------------------------------------------------------------------------
# Per-run files


def set_dotted(doc, dotted, value, what):
    keys = dotted.split(".")
    node = doc
    for k in keys[:-1]:
        if not isinstance(node, dict) or k not in node:
            raise CampaignError(f"{what}: no key '{k}' on the way to '{dotted}'")
        node = node[k]
    if not isinstance(node, dict) or keys[-1] not in node:
        raise CampaignError(f"{what}: no key '{dotted}' in the base file (typo?)")
    node[keys[-1]] = value


def absolutize(doc, base_dir):
    """Relative file references in a params file are relative to its folder: make them absolute
    so the copy in the run folder reads the same files."""
    if isinstance(doc, dict):
        return {k: absolutize(v, base_dir) for k, v in doc.items()}
    if isinstance(doc, list):
        return [absolutize(v, base_dir) for v in doc]
    if isinstance(doc, str) and doc and not doc.startswith(("/", "$")):
        cand = os.path.normpath(os.path.join(base_dir, doc))
        if os.path.isfile(cand):  # a file beside the base file (others resolve under share/)
            return cand
    return doc


MAX_BASE_DEPTH = 8  # as ParamReader (polibot/core/params.hpp)


def resolve_base(spec, overlay_path):
    """`base: FILE` of an overlay: absolute as given; relative: beside the overlay, then in the
    config folder, then in the share folder (ParamReader::from_file's order)."""
    if not isinstance(spec, str) or not spec:
        raise CampaignError(f"{overlay_path}: parameter 'base': expected a parameter file name")
    if os.path.isabs(spec):
        cands = [spec]
    else:
        cands = [os.path.join(os.path.dirname(overlay_path), spec)]
        for kind in ("config", "share"):
            try:
                cands.append(os.path.join(layout_dir(kind), spec))
            except CampaignError:  # no such folder: not a candidate
                pass
    for cand in cands:
        if os.path.isfile(cand):
            return os.path.normpath(cand)
    raise CampaignError(f"{overlay_path}: base '{spec}' not found (looked in "
                        f"{', '.join(os.path.normpath(x) for x in cands)})")


def deep_merge(base, overlay):
    """Mappings merge key by key, recursively; anything else in the overlay replaces."""
    out = dict(base)
    for k, v in overlay.items():
        out[k] = deep_merge(out[k], v) if isinstance(out.get(k), dict) and isinstance(
            v, dict) else v
    return out


def load_params_doc(path, chain=()):
    """A parameter file with its `base:` chain merged under it, as ParamReader::from_file reads
    it (same lookup, merge, depth limit, cycle check). Each file's relative file references are
    made absolute against its own folder first (absolutize), so the merged document is valid
    anywhere, e.g. as a copy in a run folder."""
    if any(os.path.realpath(c) == os.path.realpath(path) for c in chain):
        raise CampaignError(f"{chain[0]}: base files form a cycle: "
                            f"{' -> '.join(list(chain) + [path])}")
    if len(chain) > MAX_BASE_DEPTH:
        raise CampaignError(f"{chain[0]}: more than {MAX_BASE_DEPTH} nested base files: "
                            f"{' -> '.join(list(chain) + [path])}")
    doc = load_mapping(path, "top level must be a mapping of key: value")
    spec = doc.pop("base", None)
    doc = absolutize(doc, os.path.dirname(os.path.realpath(path)))
    if spec is None:
        return doc
    return deep_merge(load_params_doc(resolve_base(spec, path), chain + (path,)), doc)


def site_paths(scenario, scenario_dir):
    """A scenario's own references made absolute against its folder: planner_params (must exist)
    and the dtm terrain's dtm_file / material_file (a "${POLIBOT_MAP_DIR}/..." path stays: the
    simulator expands it per run). The run folder's copy then names the same files."""
    pp = scenario.get("planner_params")
    if pp is not None:
        pp = str(pp) if os.path.isabs(str(pp)) else os.path.join(scenario_dir, str(pp))
        if not os.path.isfile(pp):
            raise CampaignError(f"scenario: parameter 'planner_params': '{pp}' does not exist")
        scenario["planner_params"] = os.path.normpath(pp)
    terrain = scenario.get("terrain")
    if isinstance(terrain, dict) and terrain.get("type") == "dtm":
        for key in ("dtm_file", "material_file"):
            v = terrain.get(key)
            if isinstance(v, str) and v and not v.startswith(("/", "$")):
                terrain[key] = os.path.normpath(os.path.join(scenario_dir, v))
    return scenario


def site_map_files(scenario, maps):
    """(dtm, materials) of the scenario's dtm terrain for the demo monitor, "${POLIBOT_MAP_DIR}"
    expanded to this run's map folder `maps` (None: not a dtm terrain / no material file)."""
    terrain = scenario.get("terrain")
    if not isinstance(terrain, dict) or terrain.get("type") != "dtm":
        return None, None
    out = []
    for key in ("dtm_file", "material_file"):
        v = terrain.get(key)
        if isinstance(v, str) and v.startswith("${POLIBOT_MAP_DIR}"):
            v = maps + v[len("${POLIBOT_MAP_DIR}"):]
        out.append(v or None)
    return tuple(out)


def base_file(c, key, docs):
    """The file a run's `key` document starts from: the campaign's files.KEY (absolute, or
    relative to the campaign file, then share, config); for the planner without one, the
    scenario's planner_params; else the default of the build/install layout. Second value: it is
    a site's file (the run folder gets its merged copy)."""
    if key in c["files"]:
        rel = c["files"][key]
        cands = [rel] if os.path.isabs(rel) else [
            os.path.join(c["_dir"], rel), os.path.join(layout_dir("share"), rel),
            os.path.join(layout_dir("config"), rel)]
        return next((p for p in cands if os.path.exists(p)), cands[0]), False
    if key == "planner" and docs["scenario"].get("planner_params"):
        return docs["scenario"]["planner_params"], True
    kind, rel = DEFAULT_FILES[key]
    return os.path.join(layout_dir(kind), rel), False


def apply_params(c, src, params):
    """Base files (campaign `files:`, the scenario's planner_params, or the defaults; `base:`
    chains merged) with the run's parameters applied.
    Aliases: seed -> scenario.seed; map_seed -> scenario.terrain.mars_seed and
    planner.map.synthetic_seed (the simulator and the planner must load the same map);
    payload_kg -> sim.vehicle.total_mass_kg += payload. Other names are FILE.dotted.key.
    A planner from the scenario's planner_params counts as touched (written to the run folder)."""
    docs, touched = {}, set()
    for key in FILE_KEYS:  # scenario first: the planner may come from it
        path, from_site = base_file(c, key, docs)
        try:
            docs[key] = load_params_doc(path)
        except CampaignError as e:
            raise CampaignError(f"files.{key}: {e}")
        if key == "scenario":
            site_paths(docs[key], os.path.dirname(os.path.realpath(path)))
        if from_site:
            touched.add(key)
    for name, value in sorted(params.items()):
        if c["engine"] == "command":
            continue  # command campaigns only substitute {name} into the command line
        if name == "seed":
            set_dotted(docs["scenario"], "seed", int(value), "seed")
            touched.add("scenario")
        elif name == "map_seed":
            set_dotted(docs["scenario"], "terrain.mars_seed", int(value), "map_seed")
            set_dotted(docs["planner"], "map.synthetic_seed", int(value), "map_seed")
            touched.update({"scenario", "planner"})
        elif name == "payload_kg":
            m = docs["sim"]["vehicle"]["total_mass_kg"]
            set_dotted(docs["sim"], "vehicle.total_mass_kg", m + float(value), name)
            touched.add("sim")
        else:
            head, _, rest = name.partition(".")
            if head not in FILE_KEYS or not rest:
                raise CampaignError(
                    f"parameter '{name}': use seed, map_seed, payload_kg or FILE.key.path with "
                    f"FILE one of {', '.join(FILE_KEYS)}")
            set_dotted(docs[head], rest, value, f"parameter {name}")
            touched.add(head)
    return docs, touched


def write_run_files(c, src, run, run_dir):
    docs, touched = apply_params(c, src, run["params"])
    os.makedirs(run_dir, exist_ok=True)
    files = {}
    for key in FILE_KEYS:
        if key == "scenario" or key in touched:
            files[key] = os.path.join(run_dir, f"{key}.yaml")
            with open(files[key], "w") as f:
                yaml.safe_dump(docs[key], f, sort_keys=False)
    with open(os.path.join(run_dir, "params.json"), "w") as f:
        json.dump({"id": run["id"], "params": run["params"]}, f, indent=1, sort_keys=True)
    # The demo monitor scores on the site's own map (engine_commands).
    files["monitor_maps"] = site_map_files(docs["scenario"], os.path.join(run_dir, "maps"))
    return files, touched


# ----------------------------------------------------------------------------------------------
# One run


def write_status(run_dir, state, reason="", **extra):
    s = {"state": state, "reason": reason}
    s.update(extra)
    tmp = os.path.join(run_dir, "status.json.tmp")
    with open(tmp, "w") as f:
        json.dump(s, f, indent=1, sort_keys=True)
    os.replace(tmp, os.path.join(run_dir, "status.json"))


def read_status(run_dir):
    try:
        with open(os.path.join(run_dir, "status.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def tail(path, n=6):
    try:
        with open(path, errors="replace") as f:
            return " | ".join(line.strip() for line in f.readlines()[-n:])
    except OSError:
        return ""


def engine_commands(c, build, src, run, run_dir, files, touched):
    """The command lines of one run (each: argv list)."""
    bin_dir = os.path.join(build, "bin")
    dtm, mats = files.get("monitor_maps") or (None, None)
    timeout_sim = str(c["timeout_sim_s"])
    if c["engine"] == "lockstep":
        cl = [os.path.join(bin_dir, "polibot-closedloop"), "--scenario", files["scenario"],
              "--out", run_dir, "--timeout-sim", timeout_sim,
              "--candump", "1" if "candump" in c["logs"] else "0",
              "--log", "all" if "lcmlog" in c["logs"] else "monitor"]
        for key, flag in (("sim", "--sim-params"), ("proprio", "--proprio-params"),
                          ("suspension", "--suspension-params"), ("planner", "--planner-params"),
                          ("world", "--world")):
            if key in files:
                cl += [flag, files[key]]
        mon = [os.path.join(bin_dir, "polibot-demo-monitor"), "--lcm-log",
               os.path.join(run_dir, "polibot.lcmlog"), "--out", run_dir,
               "--timeout-sim", timeout_sim]
        if dtm:  # not a dtm terrain: the monitor scores without a map
            mon += ["--dtm", dtm] + (["--materials", mats] if mats else [])
        if "candump" in c["logs"]:  # motor energy from the motor-controller frames
            mon += ["--candump", os.path.join(run_dir, "can.log")]
        return [cl, mon]
    if c["engine"] == "stack":
        bad = touched - {"scenario", "planner", "world"}
        if bad:
            raise CampaignError(f"engine stack: make_stack.sh takes only scenario, planner and "
                                f"world files, not {sorted(bad)}")
        if not src or not os.path.exists(os.path.join(src, "tools/netns_run.sh")):
            raise CampaignError("engine stack needs tools/netns_run.sh of the source tree: "
                                "give --source-dir")
        st = c.get("stack", {})
        kv = [f"scenario={files['scenario']}", f"speed={st.get('speed', 8)}",
              f"timeout_sim={timeout_sim}", f"timeout_wall={st.get('timeout_wall_s', 600)}",
              f"candump={1 if 'candump' in c['logs'] else 0}"]
        if "planner" in files:
            kv.append(f"planner_params={files['planner']}")
        if "world" in files:
            kv.append(f"world={files['world']}")
        make = ["bash", os.path.join(layout_dir("share"), "demo", "make_stack.sh"), build,
                run_dir] + kv
        # A private network namespace per run: runs never hear each other's multicast.
        launch = ["bash", os.path.join(src, "tools/netns_run.sh"),
                  os.path.join(bin_dir, "polibot-launch"), os.path.join(run_dir, "stack.yaml"),
                  "--bin-dir", bin_dir, "--log-dir", os.path.join(run_dir, "logs")]
        return [make, launch]
    subst = dict(run["params"], run_dir=run_dir, bin=bin_dir, source=src or "")
    try:
        cmd = [str(a).format(**subst) for a in c["command"]]
    except (KeyError, AttributeError, IndexError, ValueError) as e:
        raise CampaignError(f"command: cannot fill in {e} (known: {', '.join(sorted(subst))})")
    if not os.path.isabs(cmd[0]) and os.path.exists(os.path.join(bin_dir, cmd[0])):
        cmd[0] = os.path.join(bin_dir, cmd[0])
    return [cmd]


def run_one(c, build, src, run, out_dir):
    """Runs one run to the end; records done/failed in its status.json. Never raises for a
    failing run (the campaign goes on)."""
    run_dir = os.path.join(out_dir, "runs", run["id"])
    prev = read_status(run_dir) or {}
    attempts = int(prev.get("attempts", 0)) + 1
    for stale in ("summary.json", "timing.json", "status.json"):
        if os.path.exists(os.path.join(run_dir, stale)):
            os.remove(os.path.join(run_dir, stale))
    os.makedirs(run_dir, exist_ok=True)
    log = os.path.join(run_dir, "run.log")
    t0 = time.monotonic()
    time_limit = float(c["limits"].get("time_s", 3600))
    try:
        files, touched = write_run_files(c, src, run, run_dir)
        cmds = engine_commands(c, build, src, run, run_dir, files, touched)
    except CampaignError as e:
        write_status(run_dir, "failed", f"bad run definition: {e}", attempts=attempts)
        return "failed"
    env = dict(os.environ, POLIBOT_MAP_DIR=os.path.join(run_dir, "maps"))
    with open(log, "w") as lf:
        for cmd in cmds:
            lf.write("$ " + " ".join(cmd) + "\n")
            lf.flush()
            left = time_limit - (time.monotonic() - t0)
            try:
                p = subprocess.run(cmd, stdout=lf, stderr=subprocess.STDOUT, env=env,
                                   timeout=max(left, 1), start_new_session=True)
            except subprocess.TimeoutExpired:
                write_status(run_dir, "failed", f"time limit {time_limit:.0f} s",
                             attempts=attempts, log_tail=tail(log))
                return "failed"
            except OSError as e:
                write_status(run_dir, "failed", f"cannot start {cmd[0]}: {e}", attempts=attempts)
                return "failed"
            # The monitor and the stack exit 1 when the goal was not reached: that is a result.
            if p.returncode not in ((0,) if c["engine"] == "command" else (0, 1)):
                write_status(run_dir, "failed", f"{os.path.basename(cmd[0])} exited with "
                             f"{p.returncode}", attempts=attempts, log_tail=tail(log))
                return "failed"
    wall = time.monotonic() - t0
    summary = os.path.join(run_dir, "summary.json")
    if not os.path.exists(summary):
        write_status(run_dir, "failed", "no summary.json written", attempts=attempts,
                     log_tail=tail(log))
        return "failed"
    try:
        with open(summary) as f:
            json.load(f)
    except ValueError as e:
        write_status(run_dir, "failed", f"summary.json is not JSON: {e}", attempts=attempts)
        return "failed"
    for name in ("polibot.lcmlog", "can.log"):
        keep = {"polibot.lcmlog": "lcmlog", "can.log": "candump"}[name]
        if keep not in c["logs"] and os.path.exists(os.path.join(run_dir, name)):
            os.remove(os.path.join(run_dir, name))
    if "maps" not in c["logs"]:
        shutil.rmtree(os.path.join(run_dir, "maps"), ignore_errors=True)
    write_status(run_dir, "done", attempts=attempts, wall_s=round(wall, 3))
    return "done"


# ----------------------------------------------------------------------------------------------
# Campaign folder


def prepare(args):
    c = load_campaign(args.campaign)
    runs = expand_runs(c)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "campaign.yaml"), "w") as f:
        yaml.safe_dump({k: v for k, v in c.items() if not k.startswith("_")}, f, sort_keys=False)
    with open(os.path.join(args.out, "runs.json"), "w") as f:
        json.dump({"name": c["name"], "campaign_file": os.path.realpath(args.campaign),
                   "runs": runs}, f, indent=1)
    return c, runs


def load_folder(out_dir):
    try:
        with open(os.path.join(out_dir, "runs.json")) as f:
            meta = json.load(f)
        c = load_campaign(meta["campaign_file"]) if os.path.exists(meta["campaign_file"]) else None
    except (OSError, ValueError, KeyError) as e:
        raise CampaignError(f"{out_dir}: not a campaign folder ({e})")
    if c is None:  # the campaign file moved: the copy in the folder has everything but its folder
        c = load_campaign(os.path.join(out_dir, "campaign.yaml"))
    return c, meta["runs"]


def counts(out_dir, runs):
    n = {"done": 0, "failed": 0, "todo": 0}
    for r in runs:
        s = read_status(os.path.join(out_dir, "runs", r["id"]))
        n[s["state"] if s and s.get("state") in ("done", "failed") else "todo"] += 1
    return n


class Progress:
    """Prints the runs of this pass that finished (and failed), with an ETA from their pace."""

    def __init__(self, total):
        self.total, self.t0 = total, time.monotonic()
        self.lock = threading.Lock()

    def show(self, finished, failed):
        with self.lock:
            el = time.monotonic() - self.t0
            left = self.total - finished
            eta = f"{el / finished * left:.0f} s" if finished > 0 else "?"
            print(f"[campaign] {finished}/{self.total} finished ({failed} failed), "
                  f"elapsed {el:.0f} s, ETA {eta}", flush=True)


def run_local(c, build, src, out_dir, todo, workers):
    prog = Progress(len(todo))
    finished = failed = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        futs = [pool.submit(run_one, c, build, src, r, out_dir) for r in todo]
        for f in concurrent.futures.as_completed(futs):
            finished += 1
            failed += f.result() != "done"
            prog.show(finished, failed)


def slurm_time(seconds):
    s = int(math.ceil(seconds))
    return f"{s // 3600:02d}:{s % 3600 // 60:02d}:{s % 60:02d}"


def submit_array(c, out_dir, ids, attempt):
    sl = c["slurm"]
    sdir = os.path.join(out_dir, "slurm")
    os.makedirs(sdir, exist_ok=True)
    lst = os.path.join(sdir, f"tasks_{attempt}.json")
    with open(lst, "w") as f:
        json.dump(ids, f)
    time_s = float(c["limits"].get("time_s", 3600))
    array = f"0-{len(ids) - 1}" + (f"%{sl['max_parallel']}" if sl.get("max_parallel") else "")
    cmd = ["sbatch", "--parsable", f"--array={array}", f"--job-name=pc-{c['name']}",
           f"--time={slurm_time(time_s * 1.2 + 60)}", f"--mem={c['limits'].get('mem', '2G')}",
           f"--cpus-per-task={sl.get('cpus_per_task', 1)}",
           f"--output={sdir}/task_{attempt}_%a.out", f"--chdir={out_dir}"]
    if sl.get("partition"):
        cmd.append(f"--partition={sl['partition']}")
    for extra in sl.get("sbatch_args", []):
        cmd.append(str(extra))
    src = ["--source-dir", SOURCE] if SOURCE else []
    cmd += ["--wrap", " ".join([sys.executable, os.path.realpath(__file__), "--build-dir", BUILD]
                               + src + ["run-task", out_dir, "--list", lst,
                                        "--index", "$SLURM_ARRAY_TASK_ID"])]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise CampaignError(f"sbatch failed: {p.stderr.strip()}")
    job = p.stdout.strip().split(";")[0]
    print(f"[campaign] submitted Slurm array job {job} ({len(ids)} tasks, attempt {attempt})",
          flush=True)
    return job, lst


def slurm_task_states(job):
    """{array index: (state, reason)} of a job's tasks, from scontrol (works without slurmdbd;
    sacct needs accounting)."""
    p = subprocess.run(["scontrol", "-o", "show", "job", job], capture_output=True, text=True)
    states = {}
    for line in p.stdout.splitlines():
        f = dict(kv.split("=", 1) for kv in line.split() if "=" in kv)
        if "ArrayTaskId" in f and f["ArrayTaskId"].isdigit():
            states[int(f["ArrayTaskId"])] = (f.get("JobState", "?"), f.get("Reason", ""))
    return states


def job_active(job):
    p = subprocess.run(["squeue", "-h", "-j", job, "-o", "%t"], capture_output=True, text=True)
    return p.returncode == 0 and bool(p.stdout.strip())


def run_slurm(c, out_dir, todo, wait):
    retries = int(c["slurm"].get("retries", 1))
    ids = [r["id"] for r in todo]
    for attempt in range(retries + 1):
        if not ids:
            break
        before = {rid: int((read_status(os.path.join(out_dir, "runs", rid)) or {}).get(
            "attempts", 0)) for rid in ids}
        job, _ = submit_array(c, out_dir, ids, attempt)
        if not wait:
            print(f"[campaign] not waiting: `polibot-campaign status {out_dir}` shows progress")
            return
        prog, shown, last_print = Progress(len(ids)), None, 0.0

        def fresh_states():  # statuses the tasks of this job wrote
            out = []
            for rid in ids:
                s = read_status(os.path.join(out_dir, "runs", rid)) or {}
                if int(s.get("attempts", 0)) > before[rid]:
                    out.append(s.get("state"))
            return len(out), sum(1 for st in out if st != "done")
        while job_active(job):
            n, now = fresh_states(), time.monotonic()
            if n != shown or now - last_print > 30:
                prog.show(*n)
                shown, last_print = n, now
            time.sleep(float(c["slurm"].get("poll_s", 5)))
        prog.show(*fresh_states())
        states = slurm_task_states(job)
        failed = []
        for i, rid in enumerate(ids):
            rd = os.path.join(out_dir, "runs", rid)
            s = read_status(rd) or {}
            fresh = int(s.get("attempts", 0)) > before[rid]  # written by this attempt's task
            if fresh and s.get("state") == "done":
                continue
            if not fresh:
                # The task ended before it could write its status (time/memory limit, node
                # failure, broken environment): Slurm's view of the task is the reason.
                st, why = states.get(i, ("unknown", "job no longer known to scontrol"))
                os.makedirs(rd, exist_ok=True)
                write_status(rd, "failed", f"Slurm task ended as {st} {why}".strip(),
                             attempts=before[rid] + 1, slurm_job=f"{job}_{i}",
                             log_tail=tail(os.path.join(out_dir, "slurm",
                                                        f"task_{attempt}_{i}.out")))
            failed.append(rid)
        ids = failed
        if ids and attempt < retries:
            print(f"[campaign] {len(ids)} failed task(s): retrying", flush=True)


# ----------------------------------------------------------------------------------------------
# Report


def wilson(k, n, z=1.959964):
    """Wilson score interval of a binomial proportion (95 % by default)."""
    if n == 0:
        return (0.0, 0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (p, max(0.0, centre - half), min(1.0, centre + half))


def quantiles(xs):
    if not xs:
        return None
    s = sorted(xs)

    def q(p):
        i = p * (len(s) - 1)
        lo, hi = int(math.floor(i)), int(math.ceil(i))
        return s[lo] + (s[hi] - s[lo]) * (i - lo)
    return {"n": len(s), "mean": sum(s) / len(s), "min": s[0], "p50": q(0.5), "p90": q(0.9),
            "max": s[-1]}


def run_metrics(summary, timing):
    # Every top-level number of the summary, then the derived metrics.
    m = {f"summary.{k}": v for k, v in summary.items()
         if isinstance(v, (int, float)) and not isinstance(v, bool)}
    d0 = summary.get("initial_distance_to_goal_m", -1)
    if summary.get("goal_reached"):
        # Driven length over the straight start-goal distance (a lower bound of the optimum).
        if d0 and d0 > 0:
            m["path_ratio"] = summary.get("distance_travelled_m", 0) / d0
        m["time_to_goal_s"] = summary.get("sim_time_s")
    t = summary.get("terrain", {})
    if t.get("labelled"):
        m["terrain_accuracy"] = t.get("accuracy")
        if "filtered_accuracy" in t:  # the temporal filter's decision on the same windows
            m["terrain_filtered_accuracy"] = t["filtered_accuracy"]
    s = summary.get("suspension", {})
    if s.get("ok_solves"):
        m["pitch_error_p95_deg"] = s.get("pitch_error_p95_deg")
    cpu = dict((timing or {}).get("cpu_s", {}))
    for name, p in summary.get("processes", {}).items():
        cpu.setdefault(name, p.get("cpu_s"))
    for name, v in cpu.items():
        if v is not None:
            m[f"cpu_s.{name}"] = v
    if timing and "init_cpu_s" in timing:
        m["cpu_s.init"] = timing["init_cpu_s"]
    if timing and "wall_time_s" in timing:
        m["wall_s"] = timing["wall_time_s"]
    elif "wall_time_s" in summary:
        m["wall_s"] = summary["wall_time_s"]
    return m


def report(out_dir):
    c, runs = load_folder(out_dir)
    rows, failures, reasons = [], [], {}
    for r in runs:
        rd = os.path.join(out_dir, "runs", r["id"])
        s = read_status(rd)
        if not s or s.get("state") != "done":
            why = s["reason"] if s else "not run yet"
            reasons[why] = reasons.get(why, 0) + 1
            failures.append({"id": r["id"], "params": r["params"], "reason": why})
            continue
        with open(os.path.join(rd, "summary.json")) as f:
            summary = json.load(f)
        timing = None
        if os.path.exists(os.path.join(rd, "timing.json")):
            with open(os.path.join(rd, "timing.json")) as f:
                timing = json.load(f)
        rows.append({"id": r["id"], "params": r["params"], "summary": summary,
                     "metrics": run_metrics(summary, timing)})
    key = c["success_key"]  # null: the runs have no pass/fail outcome (e.g. a study)
    k = sum(1 for row in rows if key and row["summary"].get(key))
    p, lo, hi = wilson(k, len(rows))
    names = sorted({n for row in rows for n in row["metrics"]})
    dists = {n: quantiles([row["metrics"][n] for row in rows if n in row["metrics"]])
             for n in names}

    def badness(row):  # not reaching the goal first, then the farthest from it, then the detour
        s = row["summary"]
        return (bool(s.get(key)), -s.get("final_distance_to_goal_m", 0),
                -row["metrics"].get("path_ratio", 0))
    worst = sorted(rows, key=badness)[:5] if key else []
    out = {
        "name": c["name"], "engine": c["engine"], "runs": len(runs), "finished": len(rows),
        "failed_or_missing": len(failures), "failure_reasons": reasons,
        "success": {"key": key, "successes": k, "rate": p, "wilson95": [lo, hi]} if key else None,
        "distributions": dists,
        "worst_runs": [{"id": w["id"], "params": w["params"],
                        "goal_reached": w["summary"].get("goal_reached"),
                        "end_reason": w["summary"].get("end_reason"),
                        "final_distance_to_goal_m": w["summary"].get("final_distance_to_goal_m"),
                        "path_ratio": w["metrics"].get("path_ratio"),
                        "rerun": f"polibot-campaign run {out_dir}/campaign.yaml --out {out_dir} "
                                 f"--only {w['id']} --force"} for w in worst],
        "failures": failures[:20],
    }
    with open(os.path.join(out_dir, "campaign.json"), "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
    png = plot(out_dir, out, rows)
    print(f"[campaign] {c['name']}: {len(rows)}/{len(runs)} runs finished" + (
        f", {key} {k}/{len(rows)} = {100 * p:.1f} % (95 % Wilson CI {100 * lo:.1f}-"
        f"{100 * hi:.1f} %)" if key else ""))
    for why, n in sorted(reasons.items()):
        print(f"[campaign]   not finished: {n} x {why}")
    print(f"[campaign] wrote {out_dir}/campaign.json" + (f" and {png}" if png else ""))
    return out


def plot(out_dir, out, rows):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("[campaign] matplotlib missing (python3-matplotlib): no PNG page", file=sys.stderr)
        return None
    panels = [n for n in ("path_ratio", "time_to_goal_s", "terrain_accuracy",
                          "pitch_error_p95_deg", "wall_s") if out["distributions"].get(n)]
    cpu = sorted(n for n in out["distributions"] if n.startswith("cpu_s."))
    n_panels = 1 + len(panels) + (1 if cpu else 0) + 1
    cols = 3
    fig, axes = plt.subplots((n_panels + cols - 1) // cols, cols, figsize=(15, 4.2 * (
        (n_panels + cols - 1) // cols)), squeeze=False)
    ax = iter(axes.flat)
    a = next(ax)
    s = out["success"] or {"key": "no success key", "rate": 0.0, "wilson95": [0.0, 0.0],
                           "successes": 0}
    a.bar([0], [100 * s["rate"]], yerr=[[100 * (s["rate"] - s["wilson95"][0])],
                                         [100 * (s["wilson95"][1] - s["rate"])]], capsize=8)
    a.set_xticks([0], [s["key"]])
    a.set_ylim(0, 100)
    a.set_ylabel("%")
    a.set_title(f"{out['name']}: {s['successes']}/{out['finished']} "
                f"({100 * s['rate']:.0f} %, 95 % CI {100 * s['wilson95'][0]:.0f}-"
                f"{100 * s['wilson95'][1]:.0f} %)")
    for n in panels:
        a = next(ax)
        a.hist([r["metrics"][n] for r in rows if n in r["metrics"]], bins=15)
        a.set_title(n)
        a.set_ylabel("runs")
    if cpu:
        a = next(ax)
        a.boxplot([[r["metrics"][n] for r in rows if n in r["metrics"]] for n in cpu])
        a.set_xticks(range(1, len(cpu) + 1), [n[6:] for n in cpu])
        a.set_title("CPU per process and run, s")
    a = next(ax)
    a.axis("off")
    lines = ["worst runs (rerun by id):"]
    for w in out["worst_runs"]:
        lines.append(f"{w['id']}  reached={w['goal_reached']}  "
                     f"left={w['final_distance_to_goal_m']}")
        lines.append("   " + json.dumps(w["params"], sort_keys=True)[:90])
    if out["failure_reasons"]:
        lines.append("not finished:")
        lines += [f"  {n} x {why[:80]}" for why, n in out["failure_reasons"].items()]
    a.text(0, 1, "\n".join(lines), va="top", family="monospace", fontsize=8)
    for a in ax:
        a.axis("off")
    fig.tight_layout()
    png = os.path.join(out_dir, "campaign.png")
    fig.savefig(png, dpi=80)
    plt.close(fig)
    return png


def manifest(out_dir):
    """A polibot-terrain dataset manifest (candump, LCM log, speed per line) of every finished run
    that kept its logs (logs: [lcmlog, candump]). polibot-terrain names a run by its candump's file
    stem, so each run's can.log is linked as training/<run id>.log."""
    c, runs = load_folder(out_dir)
    base, _ = apply_params(c, SOURCE, {})
    lines = []
    os.makedirs(os.path.join(out_dir, "training"), exist_ok=True)
    for r in runs:
        rd = os.path.join(out_dir, "runs", r["id"])
        if (read_status(rd) or {}).get("state") != "done":
            continue
        can, lcm = os.path.join(rd, "can.log"), os.path.join(rd, "polibot.lcmlog")
        if not (os.path.exists(can) and os.path.exists(lcm)):
            raise CampaignError(f"run {r['id']} has no can.log + polibot.lcmlog: the campaign "
                                f"needs logs: [lcmlog, candump]")
        link = os.path.join(out_dir, "training", r["id"] + ".log")
        if not os.path.lexists(link):
            os.symlink(os.path.relpath(can, os.path.dirname(link)), link)
        speed = r["params"].get("planner.drive.max_speed_m_s",
                                base["planner"]["drive"]["max_speed_m_s"])
        lines.append(f"training/{r['id']}.log runs/{r['id']}/polibot.lcmlog {speed}")
    path = os.path.join(out_dir, "manifest.txt")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"[campaign] {len(lines)} runs in {path} (polibot-terrain dataset --manifest {path})")


def print_params(path, dotted):
    """`polibot-campaign params`: for bash tools (make_stack.sh checks a planner file's
    replan.terrain_feedback through its base chain) and for a look at what an overlay amounts to."""
    doc = load_params_doc(path)
    if not dotted:
        yaml.safe_dump(doc, sys.stdout, sort_keys=False)
        return
    node = doc
    for k in dotted.split("."):
        if not isinstance(node, dict) or k not in node:
            raise CampaignError(f"{path}: no key '{dotted}'")
        node = node[k]
    print(node if isinstance(node, str) else json.dumps(node))  # true / 0.4 / [1, 2] / {...}


# ----------------------------------------------------------------------------------------------
# Command line


def main(argv):
    global BUILD, SOURCE
    ap = argparse.ArgumentParser(prog="polibot-campaign", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir")
    ap.add_argument("--source-dir")
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name in ("plan", "run"):
        s = sub.add_parser(name)
        s.add_argument("campaign")
        s.add_argument("--out", required=True)
        if name == "run":
            s.add_argument("--backend", choices=("local", "slurm"), default="local")
            s.add_argument("--workers", type=int, default=os.cpu_count() or 1)
            s.add_argument("--only", nargs="+", help="run ids to run")
            s.add_argument("--force", action="store_true", help="rerun finished runs too")
            s.add_argument("--no-wait", action="store_true", help="slurm: submit and return")
    sub.add_parser("status").add_argument("dir")
    sub.add_parser("report").add_argument("dir")
    sub.add_parser("manifest").add_argument("dir")
    s = sub.add_parser("run-one")
    s.add_argument("dir")
    s.add_argument("run_id")
    s = sub.add_parser("run-task")
    s.add_argument("dir")
    s.add_argument("--list", required=True)
    s.add_argument("--index", type=int, required=True)
    s = sub.add_parser("params")
    s.add_argument("file")
    s.add_argument("--get", help="dotted key; prints its value (YAML), exit 2 when absent")
    args = ap.parse_args(argv)
    try:
        if args.cmd == "params":  # no bin/ needed: bases resolve in the layout's folders
            BUILD = os.path.realpath(args.build_dir or DEFAULT_BUILD or "build")
            print_params(args.file, args.get)
            return 0
        if args.cmd in ("status", "report"):
            out_dir = os.path.realpath(args.dir)
            if args.cmd == "report":
                report(out_dir)
                return 0
            _, runs = load_folder(out_dir)
            n = counts(out_dir, runs)
            print(f"[campaign] {len(runs)} runs: {n['done']} done, {n['failed']} failed, "
                  f"{n['todo']} to do")
            return 0
        BUILD, SOURCE = locations(args)
        if args.cmd == "manifest":
            manifest(os.path.realpath(args.dir))
            return 0
        if args.cmd == "plan":
            args.out = os.path.realpath(args.out)
            _, runs = prepare(args)
            print(f"[campaign] {len(runs)} runs in {args.out}/runs.json")
            return 0
        if args.cmd in ("run-one", "run-task"):
            out_dir = os.path.realpath(args.dir)
            c, runs = load_folder(out_dir)
            if args.cmd == "run-task":
                with open(args.list) as f:
                    rid = json.load(f)[args.index]
            else:
                rid = args.run_id
            run = next((r for r in runs if r["id"] == rid), None)
            if run is None:
                raise CampaignError(f"no run {rid} in {out_dir}")
            state = run_one(c, BUILD, SOURCE, run, out_dir)
            print(f"[campaign] {rid}: {state}")
            return 0 if state == "done" else 1
        args.out = os.path.realpath(args.out)
        c, runs = prepare(args)
        todo = [r for r in runs if (not args.only or r["id"] in args.only) and (
            args.force or (read_status(os.path.join(args.out, "runs", r["id"])) or {}).get(
                "state") != "done")]
        if args.only and len(todo) < len(args.only) and not args.force:
            print("[campaign] some --only runs are finished already (use --force to rerun)")
        print(f"[campaign] {c['name']}: {len(runs)} runs, {len(runs) - len(todo)} finished "
              f"already, {len(todo)} to run ({args.backend})", flush=True)
        if args.backend == "local":
            run_local(c, BUILD, SOURCE, args.out, todo, max(1, args.workers))
        else:
            run_slurm(c, args.out, todo, not args.no_wait)
        n = counts(args.out, runs)
        print(f"[campaign] {n['done']} done, {n['failed']} failed, {n['todo']} to do; "
              f"`polibot-campaign report {args.out}` aggregates them")
        return 0
    except CampaignError as e:
        print(f"polibot-campaign: {e}", file=sys.stderr)
        return 2


BUILD = SOURCE = None
if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
