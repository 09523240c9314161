"""spinshear.simulate: the run of `spinshear simulate`, the same result object as --json, the
registry's checks as named errors, the GIL released while the engine runs, progress, and
Ctrl-C (SIGINT) stopping the engine cleanly."""

import json
import signal
import sqlite3
import subprocess
import sys
import threading
import time
import unittest

import spinshear
from support import SMALL, Scratch, options, run_spinshear

# Keys whose values are the machine's, not the run's.
MACHINE = {"wall_seconds", "particle_steps_per_second", "store"}


class Simulate(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scratch = Scratch()

    @classmethod
    def tearDownClass(cls):
        cls.scratch.close()

    def test_the_result_is_what_simulate_json_prints(self):
        printed = json.loads(run_spinshear("simulate", "--quiet", "--json",
                                           *options(SMALL)).stdout)
        steps = []
        result = spinshear.simulate(**SMALL, progress=lambda step, total: steps.append((step, total)))
        self.assertEqual(set(result), set(printed))
        for key in set(printed) - MACHINE:
            self.assertEqual(result[key], printed[key], key)
        self.assertEqual(result["schema_version"], 2)
        self.assertEqual(result["units"]["gamma_dot"], "1/t_col")
        self.assertEqual(result["sigma_plus"]["unit"], "m/t^2")
        self.assertIn("stderr", result["sigma_plus"])
        # Progress: increasing steps up to the total.
        self.assertGreater(len(steps), 2)
        self.assertEqual([s for s, _ in steps], sorted(s for s, _ in steps))
        self.assertEqual(steps[-1][0], steps[-1][1])
        self.assertEqual(steps[-1][1], result["steps"])

    def test_with_a_store_it_is_the_commands_store(self):
        ours = self.scratch / "ours.sqlite"
        theirs = self.scratch / "theirs.sqlite"
        result = spinshear.simulate(**SMALL, record_collisions=True, db=ours, progress=False)
        run_spinshear("simulate", "--quiet", *options(SMALL), "--record", "collisions,gr",
                      "--db", theirs)
        self.assertEqual(result["outcome"], "completed")
        a, b = spinshear.open(ours), spinshear.open(theirs)
        self.assertEqual(list(a.runs["run_id"]), list(b.runs["run_id"]))
        self.assertTrue(a.collisions.equals(b.collisions))
        self.assertEqual(result["collisions"], len(a.collisions))
        again = spinshear.simulate(**SMALL, record_collisions=True, db=ours, progress=False)
        self.assertEqual(again["outcome"], "already_complete")

    def test_a_bad_value_names_the_parameter_and_its_range(self):
        cases = {
            "nu": 0.95,
            "mu": -1.0,
            "box": 1.0,
            "seed": 1.5,
            "friction": "sticky",
        }
        for keyword, value in cases.items():
            with self.assertRaises(spinshear.ParameterError) as caught:
                spinshear.simulate(**dict(SMALL, **{keyword: value}), progress=False)
            error = caught.exception
            self.assertIsInstance(error, ValueError)
            self.assertEqual(error.parameter, keyword)
            self.assertTrue(str(error).startswith(keyword), str(error))
            # The registry's message, as the command line prints it.
            cli = run_spinshear("simulate", *options(dict(SMALL, **{keyword: value})),
                                check=False)
            self.assertEqual(cli.returncode, 2, cli.stderr)
            message = str(error)[len(keyword) + 2:]
            self.assertIn(message, cli.stderr)
        with self.assertRaises(spinshear.ParameterError) as caught:
            spinshear.simulate(gamma_dott=1e-3)
        self.assertIn("did you mean gamma_dot", str(caught.exception))
        with self.assertRaises(spinshear.ParameterError) as caught:
            spinshear.simulate(**SMALL, record_collisions=True, progress=False)
        self.assertIn("db", str(caught.exception))

    def test_the_engine_runs_without_the_gil(self):
        ticks = []
        done = threading.Event()

        def work():
            spinshear.simulate(**dict(SMALL, measure_strain=6.0), progress=False)
            done.set()

        thread = threading.Thread(target=work)
        thread.start()
        # Python code runs beside the engine: the main thread keeps ticking while it works.
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)
        thread.join()
        # Were the GIL held, the main thread could not tick at all until simulate returned
        # (one or two ticks); ten prove it ran beside the engine even on a loaded machine,
        # where 1 ms sleeps take far longer (a fixed count of 50 failed there).
        self.assertGreater(len(ticks), 10)

    def test_ctrl_c_stops_the_engine_cleanly(self):
        db = self.scratch / "stopped.sqlite"
        script = (
            "import sys, spinshear\n"
            "started = False\n"
            "def progress(step, total):\n"
            "    global started\n"
            "    if not started:\n"
            "        started = True\n"
            "        print('started', flush=True)\n"
            "try:\n"
            f"    spinshear.simulate(**{dict(SMALL, measure_strain=2000.0)!r}, record_collisions=True,\n"
            f"                       db={db!r}, progress=progress)\n"
            "except KeyboardInterrupt as e:\n"
            "    print('interrupted:', e, flush=True)\n"
            "    sys.exit(3)\n"
        )
        child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        self.assertEqual(child.stdout.readline().strip(), "started")
        time.sleep(0.5)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
        self.assertLess(time.monotonic() - sent, 10.0)
        self.assertEqual(child.returncode, 3, err)
        self.assertIn("interrupted: spinshear.simulate stopped at step", out)
        self.assertIn(f"the checkpoint is saved in {db}", out)
        # The store is intact: its run not complete, its checkpoint there to resume from.
        runs = spinshear.open(db).runs
        self.assertEqual(list(runs["status"]), ["interrupted"])
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as connection:
            checkpoints = connection.execute("SELECT count(*) FROM checkpoints").fetchone()[0]
        self.assertEqual(checkpoints, 1)


if __name__ == "__main__":
    unittest.main()
