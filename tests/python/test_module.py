"""The module as a user meets it: the version of the command, the registry in help()."""

import inspect
import io
import unittest
from contextlib import redirect_stdout

import spinshear
from support import run_spinshear


class Module(unittest.TestCase):
    def test_version_is_that_of_the_command(self):
        printed = run_spinshear("--version").stdout.strip()
        self.assertEqual(printed, f"spinshear {spinshear.__version__}")
        self.assertRegex(spinshear.__version__, r"^\d+\.\d+\.\d+\+(g[0-9a-f]+(-dirty)?|nogit)$")

    def test_simulate_takes_exactly_the_registry_parameters(self):
        table = spinshear.parameters()
        keywords = set(inspect.signature(spinshear.simulate).parameters) - {"db", "progress"}
        self.assertEqual(keywords, set(table["keyword"]))
        self.assertIn("nu", keywords)
        self.assertIn("record_collisions", keywords)
        # Every option of `spinshear simulate --help` that is a parameter is a keyword.
        help_text = run_spinshear("simulate", "--help").stdout
        for option in table["option"]:
            if option != "--record":
                self.assertIn(option, help_text)

    def test_help_lists_each_parameter_with_unit_and_range(self):
        out = io.StringIO()
        with redirect_stdout(out):
            help(spinshear.simulate)
        text = out.getvalue()
        for _, p in spinshear.parameters().iterrows():
            self.assertIn(f"    {p['keyword']}", text)
            self.assertIn(p["allowed"], text)
        self.assertIn("gamma_dot [1/t_col]", text)
        for name in spinshear.__all__:
            self.assertTrue(getattr(spinshear, name).__doc__, name)
        for name in ("where", "tables", "runs", "summaries", "samples", "collisions",
                     "pair_distribution", "profiles"):
            self.assertTrue(getattr(spinshear.Store, name).__doc__, name)


if __name__ == "__main__":
    unittest.main()
