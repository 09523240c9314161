"""docs/notebooks/first-study.ipynb runs from start to end (jupyter nbconvert --execute, Debian's
jupyter-nbconvert and python3-ipykernel) and draws its two figures."""

import base64
import json
import os
import shutil
import subprocess
import time
import unittest

from support import SOURCE_DIR, Scratch

NOTEBOOK = os.path.join(SOURCE_DIR, "docs", "notebooks", "first-study.ipynb")


class Notebook(unittest.TestCase):
    def test_first_study_runs_and_draws_its_figures(self):
        scratch = Scratch()
        self.addCleanup(scratch.close)
        copy = scratch / "first-study.ipynb"
        shutil.copy(NOTEBOOK, copy)
        start = time.monotonic()
        done = subprocess.run(
            ["jupyter-nbconvert", "--to", "notebook", "--execute", "--output", "executed.ipynb",
             "--ExecutePreprocessor.timeout=120", copy],
            capture_output=True, text=True, cwd=scratch.path,
            )
        seconds = time.monotonic() - start
        self.assertEqual(done.returncode, 0, done.stderr[-4000:])
        with open(scratch / "executed.ipynb") as f:
            executed = json.load(f)
        pictures = []
        for cell in executed["cells"]:
            for output in cell.get("outputs", []):
                self.assertNotEqual(output.get("output_type"), "error", output)
                if "image/png" in output.get("data", {}):
                    pictures.append(base64.b64decode(output["data"]["image/png"]))
        self.assertEqual(len(pictures), 2)
        for picture in pictures:
            self.assertTrue(picture.startswith(b"\x89PNG"))
            self.assertGreater(len(picture), 10000)
        # The figures, to be looked at (SPINSHEAR_NOTEBOOK_FIGURES=DIR keeps them).
        keep = os.environ.get("SPINSHEAR_NOTEBOOK_FIGURES")
        if keep:
            os.makedirs(keep, exist_ok=True)
            for k, picture in enumerate(pictures, 1):
                with open(os.path.join(keep, f"first-study-{k}.png"), "wb") as f:
                    f.write(picture)
        print(f"first-study.ipynb ran in {seconds:.1f} s")


if __name__ == "__main__":
    unittest.main()
