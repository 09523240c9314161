"""What the Python tests share: the built spinshear (SPINSHEAR_BINARY), scratch folders, and a
small run store written by the command line, so that the module is compared with the command."""

import os
import shutil
import subprocess
import tempfile

BINARY = os.environ["SPINSHEAR_BINARY"]
SOURCE_DIR = os.environ["SPINSHEAR_SOURCE_DIR"]

# A small sheared scene that collides a lot (a second or so): N = 65 disks in a box of 16a.
SMALL = {
    "nu": 0.5,
    "mu": 0.3,
    "box": 16.0,
    "dt": 0.01,
    "gamma_dot": 5e-3,
    "warmup_strain": 1.0,
    "measure_strain": 2.0,
    "sample_interval": 50,
}


def options(values):
    """Keyword values as the options of `spinshear simulate`."""
    args = []
    for key, value in values.items():
        args += ["--" + key.replace("_", "-"), repr(value) if isinstance(value, float) else str(value)]
    return args


def run_spinshear(*args, check=True):
    """Runs the built spinshear; returns the completed process (text)."""
    done = subprocess.run([BINARY, *args], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"spinshear {' '.join(args)} exited {done.returncode}:\n{done.stderr}")
    return done


class Scratch:
    """A temporary folder, removed at close."""

    def __init__(self):
        self.path = tempfile.mkdtemp(prefix="spinshear-python-test-")

    def __truediv__(self, name):
        return os.path.join(self.path, name)

    def close(self):
        shutil.rmtree(self.path, ignore_errors=True)
