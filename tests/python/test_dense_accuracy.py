"""scripts/dense_accuracy.py (docs/accuracy.md, "The dense states, measured again") on real run
stores: two replicas of the script's baseline setting (dt 0.02, L 60, warm-up 10, window 10), of
its window-20 knob and of its dt knob, each written by `spinshear simulate`. Its numbers are
checked against the same quantities computed here from the stores' summaries and samples. The
dt runs record no g(r), so they have no g0: the script shows it as not measured."""

import math
import os
import re
import sqlite3
import statistics
import subprocess
import sys
import unittest

from support import SOURCE_DIR, Scratch, options, run_spinshear

GAMMA_DOT = 0.005
SCENE = {"nu": 0.3, "mu": 0.3, "box": 60.0, "gamma_dot": GAMMA_DOT, "sample_interval": 50}
# (dt, warm-up strain, window strain): the baseline and the two knobs the test runs.
SETTINGS = {"base": (0.02, 10.0, 10.0), "window20": (0.02, 10.0, 20.0), "dt": (0.01, 10.0, 10.0)}


def query(path, sql, *args):
    with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:
        return db.execute(sql, args).fetchall()


def summary(path, observable):
    """(mean, stderr) of the store's one run."""
    return query(path, "SELECT mean, stderr FROM summaries WHERE observable = ?", observable)[0]


def row_of(text, start):
    """The cells of the markdown table row that begins with `start`."""
    for line in text.splitlines():
        if line.startswith(start):
            return [cell.strip() for cell in line.strip().strip("|").split("|")]
    raise AssertionError(f"no row starting {start!r} in:\n{text}")


def number(cell):
    """The first number of a cell ("+1.2 ± 0.3", "4.56e-05, 1.0, 2.0")."""
    return float(re.match(r"[+-]?[0-9.]+(e[+-]?[0-9]+)?", cell).group(0))


class DenseAccuracy(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scratch = Scratch()
        cls.stores = {}
        for name, (dt, warm, window) in SETTINGS.items():
            for replica in (0, 1):
                store = cls.scratch / f"{name}-{replica}.sqlite"
                run_spinshear("simulate", "--quiet",
                              *options(dict(SCENE, dt=dt, warmup_strain=warm,
                                            measure_strain=window)),
                              "--seed", str(11 + replica), "--replica", str(replica),
                              "--record", "samples" if name == "dt" else "samples,gr",
                              "--db", store)
                cls.stores[(name, replica)] = store
        script = os.path.join(SOURCE_DIR, "scripts", "dense_accuracy.py")
        done = subprocess.run([sys.executable, script, *cls.stores.values()],
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        cls.report = done.stdout

    @classmethod
    def tearDownClass(cls):
        cls.scratch.close()

    def test_the_replica_mean_and_block_error_are_the_summaries(self):
        cells = row_of(self.report, "| ν = 0.3, μ = 0.3 | 0.02 | 60 | 10 | 10 |")
        self.assertEqual(cells[5], "2")  # runs
        means = [summary(self.stores[("base", r)], "sigma_plus") for r in (0, 1)]
        values = [m / GAMMA_DOT ** 2 for m, _ in means]
        mean, spread, block = (float(x) for x in cells[7].split(","))
        self.assertAlmostEqual(mean / statistics.fmean(values), 1.0, delta=5e-4)
        self.assertAlmostEqual(spread, statistics.stdev(values) / abs(statistics.fmean(values))
                               * 100, delta=0.051)
        self.assertAlmostEqual(block, statistics.median(e / abs(m) * 100 for m, e in means),
                               delta=0.051)

    def test_the_paired_knob_is_the_mean_difference_per_replica(self):
        cells = row_of(self.report, "| ν = 0.3, μ = 0.3 (2 pairs) | window 20 |")
        for column, observable in ((2, "sigma_plus"), (3, "pressure"), (4, "T_t")):
            d = [(summary(self.stores[("window20", r)], observable)[0] /
                  summary(self.stores[("base", r)], observable)[0] - 1) * 100 for r in (0, 1)]
            self.assertAlmostEqual(number(cells[column]), statistics.fmean(d), delta=0.051,
                                   msg=observable)
        # g0 is in every window-20 and baseline store, in no dt store.
        self.assertNotEqual(cells[5], "—")
        dt = row_of(self.report, "| ν = 0.3, μ = 0.3 (2 pairs) | dt 0.01 |")
        self.assertEqual(dt[5], "—")
        self.assertEqual(row_of(self.report, "| ν = 0.3, μ = 0.3 | 0.01 | 60 | 10 | 10 |")[10], "—")

    def test_the_drift_blocks_are_the_samples_means(self):
        # σ̃_+ of strain 10–15 relative to the same run's 20–30, from the view `samples`.
        d = []
        for r in (0, 1):
            store = self.stores[("window20", r)]
            first = query(store, "SELECT avg(sigma_plus) FROM samples WHERE strain >= 10 AND "
                          "strain < 15")[0][0]
            last = query(store, "SELECT avg(sigma_plus) FROM samples WHERE strain >= 20 AND "
                         "strain < 30")[0][0]
            d.append((first / last - 1) * 100)
        cells = row_of(self.report, "| ν = 0.3, μ = 0.3 (2 runs) | σ̃_+ |")
        self.assertAlmostEqual(number(cells[2]), statistics.fmean(d), delta=0.051)
        se = statistics.stdev(d) / math.sqrt(2)
        self.assertAlmostEqual(float(cells[2].split("±")[1]), se, delta=0.051)

    def test_the_block_error_table_ends_with_the_summaries_error(self):
        section = self.report[self.report.index("## Block error"):]
        cells = row_of(section, "| ν = 0.3, μ = 0.3 (2 runs) |")
        errors = []
        for r in (0, 1):
            mean, stderr = summary(self.stores[("window20", r)], "sigma_plus")
            errors.append(stderr / abs(mean) * 100)
        self.assertAlmostEqual(float(cells[-1]), statistics.fmean(errors), delta=0.051)
        # Every block length has an error of its own.
        blocks = [float(c) for c in cells[1:-1]]
        self.assertEqual(len(blocks), 5)
        self.assertTrue(all(b > 0 for b in blocks), blocks)


if __name__ == "__main__":
    unittest.main()
