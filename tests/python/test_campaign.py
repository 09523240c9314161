"""spinshear.Campaign: plan, run, status, merge and tables of a tiny campaign, each what the
command of its name gives on the same file (the same runs, states and stored values), progress
through the callback, and Ctrl-C (SIGINT) stopping the runs cleanly so that a second run()
resumes them."""

import json
import os
import signal
import subprocess
import sys
import time
import unittest

import numpy as np

import spinshear
from support import BINARY, Scratch, run_spinshear

# Two runs of 65 disks (a second or so each): the small scene of the other tests at two mu.
TINY = """
[campaign]
name = "tiny"
seed = 3

[scene]
box = 16.0
dt = 0.01
warmup_strain = 1.0
measure_strain = {measure}
sample_interval = 50
record = {{ collisions = true, samples = true, gr = true }}
checkpoint_seconds = 60.0

[grid]
nu = [0.5]
mu = {mu}
gamma_dot = [5e-3]
tau_scaled = [0.0]
"""


def write_campaign(path, measure=2.0, mu="[0.3, 0.8]"):
    with open(path, "w") as f:
        f.write(TINY.format(measure=measure, mu=mu))
    return path


class CampaignTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.environ["SPINSHEAR_EXECUTABLE"] = BINARY
        cls.scratch = Scratch()
        cls.file = write_campaign(cls.scratch / "tiny.toml")

    @classmethod
    def tearDownClass(cls):
        cls.scratch.close()

    def test_plan_is_the_commands_plan(self):
        plan = spinshear.Campaign(self.file).plan(rate=1e6)
        printed = json.loads(run_spinshear("plan", "--json", "--rate", "1e6", self.file).stdout)
        self.assertEqual(list(plan["id"]), [r["id"] for r in printed["runs"]])
        self.assertEqual(list(plan["mu"]), [0.3, 0.8])
        np.testing.assert_array_equal(plan["estimated_seconds"],
                                      [r["estimated_seconds"] for r in printed["runs"]])
        self.assertEqual(plan.attrs["runs"], printed["totals"]["runs"])
        self.assertEqual(plan.attrs["estimated_seconds"], printed["totals"]["estimated_seconds"])
        self.assertEqual(list(plan.attrs["grids"]["runs"]), [2])
        self.assertEqual(plan.attrs["units"]["gamma_dot"], "1/t_col")
        # Nothing was run or written.
        self.assertFalse(os.path.exists(self.scratch / "tiny.runs"))

    def test_a_bad_campaign_names_every_problem(self):
        bad = write_campaign(self.scratch / "bad.toml", mu="[0.3, -1.0]")
        with self.assertRaises(spinshear.CampaignError) as caught:
            spinshear.Campaign(bad).plan(rate=1e6)
        self.assertIsInstance(caught.exception, ValueError)
        self.assertTrue(any("grid.mu" in d for d in caught.exception.diagnostics),
                        caught.exception.diagnostics)

    def test_run_status_merge_and_tables_are_the_commands(self):
        ours = spinshear.Campaign(self.file, dir=self.scratch / "ours")
        before = ours.status()
        self.assertEqual(list(before["state"]), ["pending"] * 2)
        reports = []
        # Every pass of the runner's loop reports (its runs take well under 0.1 s on a quiet
        # machine, so a longer interval may see none).
        report = ours.run(jobs=2, progress=reports.append, progress_seconds=0.001)
        self.assertEqual(report["completed"], 2)
        self.assertEqual(report["merge"]["runs_in_database"], 2)
        self.assertTrue(reports and all(r["total"] == 2 for r in reports))
        self.assertEqual([r["complete"] for r in reports], sorted(r["complete"] for r in reports))
        # The command on the same file, in another folder: the same runs, bit for bit.
        run_spinshear("run", "--quiet", self.file, "--dir", self.scratch / "theirs")
        a = spinshear.open(ours.database)
        b = spinshear.open(os.path.join(self.scratch / "theirs", "campaign.sqlite"))
        self.assertEqual(list(a.runs["run_id"]), list(b.runs["run_id"]))
        self.assertTrue(a.summaries[["observable", "mean", "stderr"]].equals(
            b.summaries[["observable", "mean", "stderr"]]))
        self.assertTrue(a.collisions.equals(b.collisions))

        status = ours.status()
        printed = json.loads(run_spinshear("status", "--json", ours.dir).stdout)
        self.assertEqual(list(status["id"]), [r["id"] for r in printed["runs"]])
        self.assertEqual(list(status["state"]), [r["state"] for r in printed["runs"]])
        self.assertEqual(list(status["reason"]), [r["reason"] for r in printed["runs"]])
        self.assertEqual(status.attrs["merged_runs"], 2)
        summary = printed["summary"]
        for key in ("done", "running", "failed", "interrupted", "never_started",
                    "not_stationary"):
            self.assertEqual(status.attrs["summary"][key], summary[key], key)
        self.assertAlmostEqual(status.attrs["summary"]["percent_done"], summary["percent_done"])
        # A second run() runs nothing; merge() finds the runs merged.
        self.assertEqual(ours.run(progress=False)["already_complete"], 2)
        merged = ours.merge()
        self.assertEqual((merged["merged"], merged["already_present"]), (0, 2))

        tables = ours.tables()
        self.assertIn("runs", tables)
        self.assertEqual(len(tables["runs"]), 2)
        written = ours.tables(out=self.scratch / "tables")
        command = run_spinshear("tables", ours.dir, "--out", self.scratch / "theirs-tables")
        self.assertEqual(sorted(os.path.basename(p) for p in written),
                         sorted(os.path.basename(line.split()[1])
                                for line in command.stdout.splitlines()
                                if line.startswith("wrote ")))
        for path in written:
            theirs = os.path.join(self.scratch / "theirs-tables", os.path.basename(path))
            with open(path) as f, open(theirs) as g:
                self.assertEqual(f.read().replace(os.fspath(self.scratch / "tables"), ""),
                                 g.read().replace(os.fspath(self.scratch / "theirs-tables"), ""),
                                 path)

    def test_a_campaign_that_says_merge_false_is_not_merged_and_its_tables_read_the_folder(self):
        file = self.scratch / "unmerged.toml"
        with open(file, "w") as f:
            f.write(TINY.format(measure=1.0, mu="[0.3, 0.8]").replace(
                "seed = 3\n", "seed = 3\nmerge = false\n"))
        campaign = spinshear.Campaign(file, dir=self.scratch / "unmerged")
        report = campaign.run(jobs=2, progress=False)
        self.assertEqual(report["completed"], 2)
        self.assertIsNone(report["merge"])
        self.assertFalse(os.path.exists(campaign.database))
        # tables() reads the run stores: the values of the command on the folder.
        tables = campaign.tables()
        self.assertEqual(len(tables["runs"]), 2)
        written = campaign.tables(out=self.scratch / "unmerged-tables")
        command = run_spinshear("tables", campaign.dir, "--out", self.scratch / "folder-tables")
        self.assertIn("2 complete run(s) in 2 file(s)", command.stderr)
        for path in written:
            theirs = os.path.join(self.scratch / "folder-tables", os.path.basename(path))
            with open(path) as f, open(theirs) as g:
                self.assertEqual(f.read().replace(os.fspath(self.scratch / "unmerged-tables"), ""),
                                 g.read().replace(os.fspath(self.scratch / "folder-tables"), ""),
                                 path)
        # merge=True merges whatever the file says.
        again = campaign.run(progress=False, merge=True)
        self.assertEqual(again["merge"]["runs_in_database"], 2)

    def test_ctrl_c_stops_the_runs_and_a_second_run_resumes(self):
        file = write_campaign(self.scratch / "long.toml", measure=60.0, mu="[0.3]")
        folder = self.scratch / "long"
        script = (
            "import sys, spinshear\n"
            f"campaign = spinshear.Campaign({file!r}, dir={folder!r})\n"
            "def progress(report):\n"
            "    for run_id, step, total, rate in report['running']:\n"
            "        if step > 0:\n"
            "            print('running', flush=True)\n"
            "try:\n"
            "    campaign.run(jobs=1, progress=progress, progress_seconds=0.1)\n"
            "except KeyboardInterrupt as e:\n"
            "    print('interrupted:', e, flush=True)\n"
            "    sys.exit(3)\n"
        )
        child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        self.assertEqual(child.stdout.readline().strip(), "running")
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)
        print(f"stopped {time.monotonic() - sent:.1f} s after SIGINT", file=sys.stderr)
        self.assertEqual(child.returncode, 3, err)
        self.assertIn("interrupted: spinshear.Campaign.run stopped", out)
        campaign = spinshear.Campaign(file, dir=folder)
        stopped = campaign.status()
        self.assertEqual(list(stopped["state"]), ["pending"])
        self.assertTrue(stopped["reason"][0].startswith("interrupted at step"), stopped["reason"])
        self.assertGreater(stopped["steps"][0], 0)
        self.assertTrue(stopped["checkpoint"][0])
        report = campaign.run(progress=False)
        self.assertEqual(report["completed"], 1)
        done = campaign.status()
        self.assertEqual(list(done["state"]), ["done"])
        self.assertEqual(list(done["sessions"]), [2])

    def test_a_folder_without_its_file_and_a_missing_file(self):
        with self.assertRaises(spinshear.RunnerError):
            spinshear.Campaign(self.scratch / "nowhere.toml")
        os.makedirs(self.scratch / "empty", exist_ok=True)
        with self.assertRaises(spinshear.RunnerError):
            spinshear.Campaign(self.scratch / "empty")


if __name__ == "__main__":
    unittest.main()
