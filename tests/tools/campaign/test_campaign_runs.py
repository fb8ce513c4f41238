"""polibot-campaign with real lockstep closed-loop runs (10 s of simulated time each):
the same run in two campaign folders gives byte-identical summaries; a failing run is recorded
with its reason and does not stop the others; a rerun skips finished runs and retries failed
ones; the report aggregates every run."""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

B = os.environ["POLIBOT_BUILD_DIR"]
TOOL = os.path.join(B, "bin", "polibot-campaign")


def run(*args):
    p = subprocess.run([TOOL, "--build-dir", B, *args], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def write(d, name, text):
    path = os.path.join(d, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def status(out, rid):
    with open(os.path.join(out, "runs", rid, "status.json")) as f:
        return json.load(f)


def runs_of(out):
    with open(os.path.join(out, "runs.json")) as f:
        return json.load(f)["runs"]


class Campaign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="campaign_test_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_same_run_twice_gives_identical_summaries(self):
        camp = write(self.tmp, "det.yaml", "name: det\nparameters:\n  map_seed: [31191, 5]\n"
                     "seeds: [1]\ntimeout_sim_s: 10\n")
        outs = [os.path.join(self.tmp, f"det_{i}") for i in (1, 2)]
        for out in outs:
            rc, log = run("run", camp, "--out", out, "--workers", "2")
            self.assertEqual(rc, 0, log)
        ids = [r["id"] for r in runs_of(outs[0])]
        self.assertEqual(ids, [r["id"] for r in runs_of(outs[1])])
        blobs = {}
        for rid in ids:
            a, b = (open(os.path.join(o, "runs", rid, "summary.json"), "rb").read() for o in outs)
            self.assertEqual(a, b, f"run {rid}: summaries differ between two executions")
            s = json.loads(a)
            self.assertNotIn("wall_time_s", s)  # machine-dependent numbers live in timing.json
            self.assertGreater(s["distance_travelled_m"], 0.5)  # the rover really drove
            self.assertGreater(s["suspension"]["ok_solves"], 100)
            blobs[rid] = a
        # Different maps give different runs (the summary is not a constant).
        self.assertNotEqual(blobs[ids[0]], blobs[ids[1]])

    def test_failure_is_recorded_and_rerun_resumes(self):
        camp = write(self.tmp, "fail.yaml",
                     "name: fail\nparameters:\n  planner.drive.max_speed_m_s: [0.4, -1.0]\n"
                     "seeds: [1]\ntimeout_sim_s: 10\n")
        out = os.path.join(self.tmp, "fail")
        rc, log = run("run", camp, "--out", out, "--workers", "2")
        self.assertEqual(rc, 0, log)  # a failed run does not fail the campaign
        by_speed = {r["params"]["planner.drive.max_speed_m_s"]: r["id"] for r in runs_of(out)}
        good, bad = by_speed[0.4], by_speed[-1.0]
        self.assertEqual(status(out, good)["state"], "done")
        s = status(out, bad)
        self.assertEqual(s["state"], "failed")
        self.assertIn("polibot-closedloop exited with 2", s["reason"])
        self.assertIn("max_speed_m_s", s["log_tail"])  # the parameter error names the key
        done_before = os.path.getmtime(os.path.join(out, "runs", good, "summary.json"))
        rc, log = run("run", camp, "--out", out, "--workers", "1")
        self.assertEqual(rc, 0, log)
        self.assertIn("1 finished already, 1 to run", log)
        self.assertEqual(status(out, good)["attempts"], 1)
        self.assertEqual(os.path.getmtime(os.path.join(out, "runs", good, "summary.json")),
                         done_before)
        self.assertEqual(status(out, bad)["attempts"], 2)
        rc, log = run("report", out)
        self.assertEqual(rc, 0, log)
        with open(os.path.join(out, "campaign.json")) as f:
            rep = json.load(f)
        self.assertEqual(rep["runs"], 2)
        self.assertEqual(rep["finished"], 1)
        self.assertEqual(sum(rep["failure_reasons"].values()), 1)
        self.assertEqual(rep["worst_runs"][0]["id"], good)
        self.assertIn(f"--only {good}", rep["worst_runs"][0]["rerun"])
        lo, hi = rep["success"]["wilson95"]
        self.assertLessEqual(lo, rep["success"]["rate"])
        self.assertGreaterEqual(hi, rep["success"]["rate"])
        self.assertIn("summary.distance_travelled_m", rep["distributions"])
        self.assertIn("cpu_s.planner", rep["distributions"])
        png = os.path.join(out, "campaign.png")
        self.assertTrue(os.path.exists(png))
        with open(png, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

    def test_command_engine_runs_any_program(self):
        camp = write(self.tmp, "cmd.yaml", """name: cmd
engine: command
command: [/bin/sh, -c, "[ {x} -lt 3 ] && printf '{{\\"value\\": %s}}' {x} > {run_dir}/summary.json"]
parameters:
  x: [1, 2, 5]
seeds: [1]
success_key: null
""")
        out = os.path.join(self.tmp, "cmd")
        rc, log = run("run", camp, "--out", out, "--workers", "2")
        self.assertEqual(rc, 0, log)
        rc, log = run("report", out)
        self.assertEqual(rc, 0, log)
        with open(os.path.join(out, "campaign.json")) as f:
            rep = json.load(f)
        self.assertIsNone(rep["success"])
        self.assertEqual(rep["distributions"]["summary.value"]["n"], 2)
        self.assertAlmostEqual(rep["distributions"]["summary.value"]["mean"], 1.5)
        self.assertEqual(list(rep["failure_reasons"]), ["sh exited with 1"])

    def test_bad_campaign_file_is_a_clear_error(self):
        camp = write(self.tmp, "bad.yaml", "name: bad\nparameters:\n  speed: [1]\n")
        rc, log = run("run", camp, "--out", os.path.join(self.tmp, "bad"))
        # The run definition is checked per run: the run fails with the reason, nothing crashes.
        self.assertEqual(rc, 0, log)
        rid = runs_of(os.path.join(self.tmp, "bad"))[0]["id"]
        self.assertIn("FILE.key.path", status(os.path.join(self.tmp, "bad"), rid)["reason"])
        rc, log = run("run", write(self.tmp, "bad2.yaml", "nmae: x\n"), "--out",
                      os.path.join(self.tmp, "bad2"))
        self.assertEqual(rc, 2)
        self.assertIn("unknown key 'nmae'", log)


if __name__ == "__main__":
    unittest.main(verbosity=2)
