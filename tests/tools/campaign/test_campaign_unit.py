"""polibot-campaign without running anything: run expansion, run ids, parameters into the process
files, campaign-file errors, the Wilson interval."""
import importlib.util
import os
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
