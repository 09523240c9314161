"""spinshear.open: the tables of a store as DataFrames, the same values as SQL reads from the
same file (the recipe of docs/python.md), the where filter of --runs, and the figure tables of
`spinshear tables`."""

import os
import sqlite3
import unittest

import numpy as np
import pandas as pd

import spinshear
from support import SMALL, Scratch, options, run_spinshear


def read_sql(path, query):
    with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:
        return pd.read_sql_query(query, db)


def assert_same(test, frame, expected):
    """The module's columns equal SQL's, NULL as NaN (or NA), bit for bit."""
    test.assertEqual(len(frame), len(expected))
    for column in expected.columns:
        ours = frame[column]
        theirs = expected[column]
        if ours.dtype == object or theirs.dtype == object:
            test.assertEqual(list(ours.where(ours.notna(), None)),
                             list(theirs.where(theirs.notna(), None)), column)
        else:
            a = ours.to_numpy(dtype=float, na_value=np.nan)
            b = theirs.to_numpy(dtype=float, na_value=np.nan)
            np.testing.assert_array_equal(a, b, err_msg=column)


class Stores(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scratch = Scratch()
        cls.stores = []
        # Two runs by the command line, one in each collision precision, merged.
        for mu, precision in ((0.3, "single"), (0.8, "double")):
            store = cls.scratch / f"mu{mu}.sqlite"
            run_spinshear("simulate", "--quiet", *options(dict(SMALL, mu=mu)), "--record",
                          "collisions,samples,gr,collision_precision,collision_books",
                          "--collision-precision", precision, "--collision-books", "true",
                          "--db", store)
            cls.stores.append(store)
        cls.campaign = cls.scratch / "campaign.sqlite"
        report = spinshear.merge(cls.stores, cls.campaign)
        assert report["merged"] == 2, report

    @classmethod
    def tearDownClass(cls):
        cls.scratch.close()

    def test_collisions_are_the_views_values_for_both_precisions(self):
        store = spinshear.open(self.campaign)
        frame = store.collisions
        expected = read_sql(self.campaign, "SELECT * FROM collisions_derived ORDER BY run, "
                                           "collision_id")
        self.assertGreater(len(frame), 500)
        # Every column of the view, in its order (run first: the frame's rows are keyed by it).
        self.assertEqual(list(frame.columns),
                         ["run"] + [c for c in expected.columns if c != "run"])
        assert_same(self, frame, expected)
        for column in ("friction_work", "normal_work", "spring_energy"):
            self.assertEqual(frame.attrs["units"][column], "m a^2/t^2")
        self.assertGreater(frame["friction_work"].max(), 0.0)
        self.assertEqual(frame["complete"].dtype, bool)
        self.assertEqual(frame.attrs["units"]["pre_xi_n"], "a/t")
        self.assertEqual(frame.attrs["units"]["theta"], "rad")
        self.assertTrue(isinstance(frame["beta"].to_numpy(), np.ndarray))

    def test_collisions_read_by_threads_are_the_one_thread_read(self):
        one = spinshear.open(self.campaign, threads=1).collisions
        self.assertEqual(len(set(one["run"])), 2)
        # Row order: the runs' keys, then the engine's order within each run.
        self.assertTrue((one[["run", "collision_id"]].diff().dropna() >= 0).all().all())
        self.assertTrue(one["collision_id"].is_monotonic_increasing)
        for threads in (2, 3, None):
            many = spinshear.open(self.campaign, threads=threads).collisions
            self.assertTrue(many.equals(one), threads)  # every element, NaN where NaN
            self.assertEqual(list(many.columns), list(one.columns))
            self.assertEqual(many.attrs, one.attrs)
        some = spinshear.open(self.campaign).read_collisions(["theta", "run", "beta"], threads=2)
        self.assertEqual(list(some.columns), ["theta", "run", "beta"])
        self.assertTrue(some.equals(one[["theta", "run", "beta"]]))
        self.assertEqual(some.attrs["units"], {"theta": "rad", "run": "1", "beta": "1"})
        with self.assertRaises(ValueError) as caught:
            spinshear.open(self.campaign).read_collisions(["theta", "phi"])
        self.assertIn("'phi'", str(caught.exception))
        self.assertIn("pre_xi_t", str(caught.exception))
        with self.assertRaises(ValueError):
            spinshear.open(self.campaign, threads=-1).collisions

    def test_tables_are_the_stored_rows_with_units(self):
        store = spinshear.open(self.campaign)
        self.assertEqual(len(store.run_keys), 2)
        runs = store.runs
        assert_same(self, runs[["run", "run_id", "nu", "mu", "gamma_dot", "tau_scaled", "box"]],
                    read_sql(self.campaign, "SELECT run, run_id, nu, mu, gamma_dot, tau_scaled, "
                                            "box FROM runs ORDER BY run"))
        self.assertEqual(runs.attrs["units"]["gamma_dot"], "1/t_col")
        self.assertEqual(runs.attrs["units"]["box"], "a")
        summaries = store.summaries
        for column in ("mean", "stderr", "blocks", "converged", "unit", "drift_z", "stationary"):
            self.assertIn(column, summaries.columns)
        assert_same(self, summaries[["run", "observable", "mean", "stderr", "blocks"]],
                    read_sql(self.campaign, "SELECT run, observable, mean, stderr, blocks FROM "
                                            "summaries ORDER BY run, observable"))
        self.assertEqual(summaries.attrs["units"]["sigma_plus"], "m/t^2")
        samples = store.samples
        assert_same(self, samples[["run", "step", "strain", "sigma_plus", "T_t"]],
                    read_sql(self.campaign, "SELECT run, step, strain, sigma_plus, T_t FROM "
                                            "samples ORDER BY run, step"))
        self.assertEqual(samples.attrs["units"]["sigma_plus"], "m/t^2")
        self.assertEqual(samples.attrs["units"]["T_t"], "a^2/t^2")
        g = store.pair_distribution
        self.assertEqual(g.attrs["units"]["r"], "a")
        self.assertGreater(len(g), 10)
        self.assertEqual(len(store.profiles), read_sql(self.campaign, "SELECT count(*) AS n FROM "
                                                                      "profiles").n[0])

    def test_where_is_the_runs_condition_with_its_guards(self):
        store = spinshear.open(self.campaign, where="mu > 0.5")
        self.assertEqual(list(store.runs["mu"]), [0.8])
        self.assertEqual(set(store.collisions["run"]), set(store.runs["run"]))
        self.assertEqual(set(store.samples["run"]), set(store.runs["run"]))
        self.assertEqual(len(spinshear.open(self.campaign).where("mu < 0.5").runs), 1)
        for bad in ("mu < 0.4); SELECT 1", "mu < 0.9; SELECT 1", "mu < (0.4", "no_column > 1"):
            with self.assertRaises(ValueError) as caught:
                spinshear.open(self.campaign, where=bad)
            self.assertIn(bad, str(caught.exception))
        recursive = ("run IN (WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c) "
                     "SELECT x FROM c)")
        with self.assertRaises(ValueError) as caught:
            spinshear.Store(self.campaign, recursive, seconds=0.5)
        self.assertIn("ran longer than 0.5 s", str(caught.exception))

    def test_a_run_store_a_folder_and_files_that_are_not_stores(self):
        store = spinshear.open(self.stores[0])
        self.assertEqual(len(store.runs), 1)
        self.assertEqual(len(store.collisions),
                         read_sql(self.stores[0], "SELECT count(*) AS n FROM collisions").n[0])
        folder = self.scratch / "folder"
        os.makedirs(folder, exist_ok=True)
        with self.assertRaises(spinshear.StoreError) as caught:
            spinshear.open(folder)
        self.assertIn("campaign.sqlite", str(caught.exception))
        os.link(self.campaign, os.path.join(folder, "campaign.sqlite"))
        self.assertEqual(len(spinshear.open(folder).runs), 2)
        with self.assertRaises(spinshear.StoreError) as caught:
            spinshear.open(self.scratch / "missing.sqlite")
        self.assertIn("missing.sqlite", str(caught.exception))
        text = self.scratch / "notes.sqlite"
        with open(text, "w") as f:
            f.write("not a database\n")
        with self.assertRaises(spinshear.NotAStoreError) as caught:
            spinshear.open(text)
        self.assertIn("notes.sqlite", str(caught.exception))
        with open(text) as f:
            self.assertEqual(f.read(), "not a database\n")  # left as it was

    def test_figure_tables_are_those_of_the_command(self):
        out = self.scratch / "tables"
        run_spinshear("tables", self.campaign, "--out", out)
        tables = spinshear.open(self.campaign).tables()
        for name in ("runs", "figure4", "figure5"):
            path = os.path.join(out, f"{name}.csv")
            csv = pd.read_csv(path, comment="#")
            frame = tables[name]
            self.assertEqual(list(frame.columns), list(csv.columns), name)
            with open(path) as f:
                units = next(l for l in f if l.startswith("# units: "))[9:].rstrip("\n")
            self.assertEqual(",".join(frame.attrs["units"].get(c, "") for c in frame.columns), units)
            for column in csv.columns:
                if csv[column].dtype.kind == "f":
                    # The CSV keeps 10 significant digits.
                    np.testing.assert_allclose(frame[column].astype(float), csv[column],
                                               rtol=1e-9, equal_nan=True, err_msg=column)
        self.assertIn("beta_bar", tables["figure5"].columns)
        self.assertTrue(tables["figure5"].attrs["title"])
        only = spinshear.open(self.campaign, where="mu > 0.5").tables()
        self.assertEqual(len(only["runs"]), 1)


if __name__ == "__main__":
    unittest.main()
