"""polibot-campaign without running anything: run expansion, run ids, parameters into the process
files, campaign-file errors, the Wilson interval."""
import importlib.util
import os
import subprocess
import sys
import tempfile
import unittest

SRC = os.environ["POLIBOT_SOURCE_DIR"]
spec = importlib.util.spec_from_file_location(
    "polibot_campaign", os.path.join(SRC, "tools/campaign/polibot_campaign.py"))
pc = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pc)
pc.BUILD = os.environ["POLIBOT_BUILD_DIR"]  # base files: its etc/polibot and share/polibot


def campaign(text):
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write(text)
    f.close()
    return pc.load_campaign(f.name)


class Expansion(unittest.TestCase):
    def test_grid_times_sample_times_seeds(self):
        c = campaign("parameters:\n  planner.drive.max_speed_m_s: [0.3, 0.4, 0.5]\n"
                     "  map_seed: {randint: [1, 1000]}\nsample: 4\nseeds: [1, 2]\n")
        runs = pc.expand_runs(c)
        self.assertEqual(len(runs), 3 * 4 * 2)
        self.assertEqual(len({r["id"] for r in runs}), len(runs))
        self.assertEqual(len({r["params"]["map_seed"] for r in runs}), 4)

    def test_ids_depend_only_on_parameters(self):
        a = pc.expand_runs(campaign("parameters:\n  map_seed: {randint: [1, 1000000000]}\n"
                                    "sample: 3\nsample_seed: 5\n"))
        b = pc.expand_runs(campaign("parameters:\n  map_seed: {randint: [1, 1000000000]}\n"
                                    "sample: 6\nsample_seed: 5\n"))
        # A grown sample keeps the first draws and their ids (their results stay valid).
        self.assertEqual([r["id"] for r in a], [r["id"] for r in b[:3]])
        c = pc.expand_runs(campaign("parameters:\n  map_seed: {randint: [1, 1000000000]}\n"
                                    "sample: 3\nsample_seed: 6\n"))
        self.assertNotEqual([r["id"] for r in a], [r["id"] for r in c])

    def test_unknown_key_and_engine_are_errors(self):
        with self.assertRaisesRegex(pc.CampaignError, "unknown key 'sampel'"):
            campaign("sampel: 3\n")
        with self.assertRaisesRegex(pc.CampaignError, "engine must be"):
            campaign("engine: magic\n")
        with self.assertRaisesRegex(pc.CampaignError, "need sample"):
            pc.expand_runs(campaign("parameters:\n  map_seed: {randint: [1, 9]}\nsample: 0\n"))
        with self.assertRaisesRegex(pc.CampaignError, "bad randint arguments"):
            pc.expand_runs(campaign("parameters:\n  map_seed: {randint: [1, x]}\nsample: 2\n"))


class Parameters(unittest.TestCase):
    def test_map_seed_reaches_simulator_and_planner(self):
        c = campaign("parameters: {}\n")
        docs, touched = pc.apply_params(c, SRC, {"map_seed": 77, "seed": 3})
        self.assertEqual(docs["scenario"]["terrain"]["mars_seed"], 77)
        self.assertEqual(docs["planner"]["map"]["synthetic_seed"], 77)
        self.assertEqual(docs["scenario"]["seed"], 3)
        self.assertEqual(touched, {"scenario", "planner"})
        # A relative file reference (the world's geometry file, beside it) still names the same
        # existing file when the copy is read from a run folder.
        self.assertTrue(os.path.isabs(docs["world"]["geometry_file"]))
        self.assertTrue(os.path.exists(docs["world"]["geometry_file"]))

    def test_payload_adds_to_the_base_mass(self):
        c = campaign("parameters: {}\n")
        base, _ = pc.apply_params(c, SRC, {})
        docs, touched = pc.apply_params(c, SRC, {"payload_kg": 12.5})
        self.assertAlmostEqual(docs["sim"]["vehicle"]["total_mass_kg"],
                               base["sim"]["vehicle"]["total_mass_kg"] + 12.5)
        self.assertIn("sim", touched)

    def test_a_misspelt_key_is_an_error_not_a_new_key(self):
        c = campaign("parameters: {}\n")
        with self.assertRaisesRegex(pc.CampaignError, "max_sped"):
            pc.apply_params(c, SRC, {"planner.drive.max_sped": 1.0})
        with self.assertRaisesRegex(pc.CampaignError, "FILE.key.path"):
            pc.apply_params(c, SRC, {"speed": 1.0})


FIXTURES = os.path.join(SRC, "tests/fixtures/site")


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


class Overlays(unittest.TestCase):
    """`base:` chains resolved as ParamReader::from_file does (params.hpp)."""

    def test_nested_mappings_merge_and_lists_replace(self):
        d = tempfile.mkdtemp()
        write(os.path.join(d, "base.yaml"), "a: {x: 1, y: {p: 1, q: 2}}\nl: [1, 2, 3]\nk: 1\n")
        write(os.path.join(d, "sub/over.yaml"),
              "base: ../base.yaml\na: {y: {q: 5}}\nl: [9]\nnew: 2\n")
        doc = pc.load_params_doc(os.path.join(d, "sub/over.yaml"))
        self.assertEqual(doc, {"a": {"x": 1, "y": {"p": 1, "q": 5}}, "l": [9], "k": 1, "new": 2})

    def test_missing_base_and_cycle_are_errors(self):
        d = tempfile.mkdtemp()
        write(os.path.join(d, "o.yaml"), "base: nowhere_at_all.yaml\n")
        with self.assertRaisesRegex(pc.CampaignError,
                                    "o.yaml: base 'nowhere_at_all.yaml' not found"):
            pc.load_params_doc(os.path.join(d, "o.yaml"))
        write(os.path.join(d, "a.yaml"), "base: b.yaml\n")
        write(os.path.join(d, "b.yaml"), "base: a.yaml\n")
        with self.assertRaisesRegex(pc.CampaignError, "cycle: .*a.yaml -> .*b.yaml -> .*a.yaml"):
            pc.load_params_doc(os.path.join(d, "a.yaml"))

    def test_base_in_the_config_folder_and_paths_of_the_base(self):
        # planner_site.yaml: `base: planner.yaml` of the build's config folder.
        doc = pc.load_params_doc(os.path.join(FIXTURES, "planner_site.yaml"))
        with open(os.path.join(pc.layout_dir("config"), "planner.yaml")) as f:
            shipped = pc.yaml.safe_load(f)
        self.assertEqual(doc["drive"]["max_speed_m_s"], 0.25)
        self.assertEqual(doc["drive"]["goal_tolerance_m"], shipped["drive"]["goal_tolerance_m"])
        self.assertFalse(doc["replan"]["terrain_feedback"])
        self.assertEqual(doc["local"], shipped["local"])
        self.assertNotIn("base", doc)
        d = tempfile.mkdtemp()
        write(os.path.join(d, "maps/dtm.tif"), "x")
        write(os.path.join(d, "base.yaml"), "map: {dtm: maps/dtm.tif}\n")
        write(os.path.join(d, "site/o.yaml"), "base: ../base.yaml\n")
        doc = pc.load_params_doc(os.path.join(d, "site/o.yaml"))
        self.assertEqual(doc["map"]["dtm"], os.path.join(os.path.realpath(d), "maps/dtm.tif"))


class Site(unittest.TestCase):
    """A scenario that brings its own planner parameters and map (planner_params, terrain)."""

    def test_scenario_planner_params_give_a_merged_planner_file(self):
        c = campaign(f"files: {{scenario: {FIXTURES}/site_flat.yaml}}\n"
                     "parameters: {planner.local.window_m: 30}\n")
        run = pc.expand_runs(c)[0]
        run_dir = tempfile.mkdtemp()
        files, touched = pc.write_run_files(c, SRC, run, run_dir)
        self.assertEqual(files["planner"], os.path.join(run_dir, "planner.yaml"))
        with open(files["planner"]) as f:
            planner = pc.yaml.safe_load(f)
        with open(os.path.join(pc.layout_dir("config"), "planner.yaml")) as f:
            shipped = pc.yaml.safe_load(f)
        self.assertEqual(planner["drive"]["max_speed_m_s"], 0.25)  # the site's overlay
        self.assertFalse(planner["replan"]["terrain_feedback"])
        self.assertEqual(planner["local"]["window_m"], 30)  # the run's parameter, a base key
        self.assertEqual(planner["hapf"], shipped["hapf"])  # the base's others
        self.assertNotIn("base", planner)
        with open(files["scenario"]) as f:  # the run's copy names the same site file
            self.assertEqual(pc.yaml.safe_load(f)["planner_params"],
                             os.path.join(FIXTURES, "planner_site.yaml"))
        cmds = pc.engine_commands(c, pc.BUILD, None, run, run_dir, files, touched)
        cl = cmds[0]
        self.assertEqual(cl[cl.index("--planner-params") + 1], files["planner"])
        self.assertNotIn("--dtm", cmds[1])  # a flat site: the monitor has no map

    def test_campaign_planner_file_wins_over_the_site(self):
        d = tempfile.mkdtemp()
        write(os.path.join(d, "mine.yaml"), "base: planner.yaml\ndrive: {max_speed_m_s: 0.33}\n")
        c = campaign(f"files: {{scenario: {FIXTURES}/site_flat.yaml, planner: {d}/mine.yaml}}\n")
        docs, touched = pc.apply_params(c, SRC, {})
        self.assertEqual(docs["planner"]["drive"]["max_speed_m_s"], 0.33)
        self.assertTrue(docs["planner"]["replan"]["terrain_feedback"])
        self.assertNotIn("planner", touched)  # its own file (the planner merges it) is passed

    def test_monitor_scores_on_the_scenario_map(self):
        run_dir = tempfile.mkdtemp()
        c = campaign(f"files: {{scenario: {FIXTURES}/site_dtm.yaml}}\n")
        run = pc.expand_runs(c)[0]
        files, touched = pc.write_run_files(c, SRC, run, run_dir)
        mon = pc.engine_commands(c, pc.BUILD, None, run, run_dir, files, touched)[1]
        self.assertEqual(mon[mon.index("--dtm") + 1], os.path.join(FIXTURES, "maps/site_dtm.tif"))
        self.assertEqual(mon[mon.index("--materials") + 1],
                         os.path.join(run_dir, "maps", "site_materials.tif"))
        c = campaign("parameters: {}\n")  # the default scenario: the synthetic Mars map
        files, touched = pc.write_run_files(c, SRC, run, run_dir)
        mon = pc.engine_commands(c, pc.BUILD, None, run, run_dir, files, touched)[1]
        self.assertEqual(mon[mon.index("--dtm") + 1],
                         os.path.join(run_dir, "maps", "mars_default_dtm.tif"))
        self.assertNotIn("planner", files)  # no site planner: the planner's default

    def test_params_command_prints_merged_values(self):
        out = subprocess.run(
            [sys.executable, os.path.join(SRC, "tools/campaign/polibot_campaign.py"),
             "--build-dir", pc.BUILD, "params", os.path.join(FIXTURES, "planner_site.yaml"),
             "--get", "replan.terrain_feedback"], capture_output=True, text=True)
        self.assertEqual((out.returncode, out.stdout), (0, "false\n"), out.stderr)
        out = subprocess.run(
            [sys.executable, os.path.join(SRC, "tools/campaign/polibot_campaign.py"),
             "--build-dir", pc.BUILD, "params", os.path.join(FIXTURES, "planner_site.yaml"),
             "--get", "replan.no_such_key"], capture_output=True, text=True)
        self.assertEqual(out.returncode, 2)


class FeedbackAb(unittest.TestCase):
    """feedback_ab.py --campaign: a name in campaigns/ or a file, its relative files kept valid."""

    def test_campaign_by_name_and_by_file(self):
        fspec = importlib.util.spec_from_file_location(
            "feedback_ab", os.path.join(SRC, "tools/campaign/feedback_ab.py"))
        fa = importlib.util.module_from_spec(fspec)
        fspec.loader.exec_module(fa)
        self.assertEqual(fa.find_campaign("terrain_feedback_ab", pc.BUILD),
                         os.path.join(SRC, "tools/campaign/campaigns/terrain_feedback_ab.yaml"))
        d = tempfile.mkdtemp()
        write(os.path.join(d, "site/sand.yaml"), "name: sand\n")
        write(os.path.join(d, "ab_site.yaml"),
              "name: ab_site\nfiles: {scenario: site/sand.yaml}\n"
              "parameters: {planner.replan.terrain_feedback: [true, false]}\n")
        out = tempfile.mkdtemp()
        args = fa.argparse.Namespace(campaign=os.path.join(d, "ab_site.yaml"), build_dir=pc.BUILD,
                                     seeds=["5"], timeout_sim=0, scenario="", out=out)
        path = fa.write_campaign(args)
        with open(path) as f:
            c = pc.yaml.safe_load(f)
        self.assertEqual(c["files"]["scenario"],
                         os.path.join(os.path.realpath(d), "site/sand.yaml"))
        self.assertEqual(c["seeds"], [5])
        with self.assertRaises(SystemExit):
            fa.find_campaign("no_such_campaign", pc.BUILD)


class Wilson(unittest.TestCase):
    def test_published_values(self):
        # Wilson score 95 % intervals as tabulated by Newcombe (1998), Stat. Med. 17, Table I:
        # 81/263 -> 0.2553-0.3662, 15/148 -> 0.0624-0.1605, 0/20 -> 0-0.1611.
        for k, n, lo, hi in ((81, 263, 0.2553, 0.3662), (15, 148, 0.0624, 0.1605),
                             (0, 20, 0.0, 0.1611)):
            p, a, b = pc.wilson(k, n)
            self.assertAlmostEqual(p, k / n)
            self.assertAlmostEqual(a, lo, places=4)
            self.assertAlmostEqual(b, hi, places=4)

    def test_no_runs_gives_the_whole_range(self):
        self.assertEqual(pc.wilson(0, 0), (0.0, 0.0, 1.0))


if __name__ == "__main__":
    unittest.main(verbosity=2)
