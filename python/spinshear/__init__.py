"""spinshear from Python: runs and stores of sheared, torqued frictional disks.

The module is built from the same C++ libraries as the ``spinshear`` command; nothing here
computes what the libraries compute (docs/python.md):

- ``spinshear.open(path, where=None)`` opens a run store, a campaign database or a campaign
  folder read-only and gives its tables as pandas DataFrames (``runs``, ``summaries``,
  ``samples``, ``collisions``, ``pair_distribution``, ``profiles``, ``run_results``) and the
  figure tables of ``spinshear tables`` (``tables()``), with the units in ``DataFrame.attrs``;
- ``spinshear.simulate(nu=0.7, mu=0.3, ...)`` runs one scene with the registry's parameters as
  keyword arguments and returns what ``spinshear simulate --json`` prints;
- ``spinshear.Campaign(file)`` plans, runs, follows, merges and tabulates a campaign as
  ``spinshear plan``, ``run``, ``status``, ``merge`` and ``tables`` do, on the same library code;
- ``spinshear.merge(stores, database)`` merges run stores into one campaign database.

Errors: ``ParameterError`` (a ``ValueError``) names the parameter and its allowed range;
``StoreError`` (an ``OSError``) names the file; ``NotAStoreError`` (a ``StoreError``) a file
that is not a spinshear store; a ``where`` condition that is not one SQL expression, or runs
longer than its time limit, raises ``ValueError``; a campaign file with problems raises ``CampaignError`` (a ``ValueError``) with
every diagnostic in ``diagnostics``.
"""

import inspect as _inspect
import json as _json
import os as _os
import sys as _sys

from spinshear import _core
from spinshear._core import (
    CampaignError,
    NotAStoreError,
    ParameterError,
    RunnerError,
    StoreError,
    __version__,
)

ParameterError.__doc__ = (
    "A run parameter's value is refused: `parameter` is the keyword, the message the registry's "
    "(the allowed range or values)."
)
StoreError.__doc__ = "A store cannot be opened or read: the message names the file and why."
NotAStoreError.__doc__ = "The file is not a spinshear store (or one of a newer spinshear)."
CampaignError.__doc__ = (
    "A campaign file is refused: `diagnostics` lists every problem as 'file:line: key: message'."
)
RunnerError.__doc__ = "A campaign folder cannot be prepared or a run-one child cannot be started."

__all__ = [
    "__version__",
    "open",
    "simulate",
    "merge",
    "parameters",
    "Store",
    "Campaign",
    "CampaignError",
    "RunnerError",
    "ParameterError",
    "StoreError",
    "NotAStoreError",
]

_open_builtin = open

# The stored tables a Store reads, each keyed by run (docs/schema.md).
_TABLES = ("runs", "summaries", "run_results", "samples", "pair_distribution", "profiles")
# Columns that hold 0 or 1 (or NULL): shown as booleans.
_FLAGS = {"complete", "converged", "stationary", "warmup_auto"}


def _frame(columns, units_by="column"):
    """A DataFrame from the reader's columns [(name, values, missing, unit)]; units in attrs."""
    import numpy as np
    import pandas as pd

    data = {}
    units = {}
    for name, values, missing, unit in columns:
        if isinstance(values, list):  # text
            if missing is not None:
                values = [None if m else v for v, m in zip(values, missing)]
            values = np.array(values, dtype=object)
        elif name in _FLAGS and values.dtype.kind == "i":
            values = (
                pd.arrays.BooleanArray(values.astype(bool), missing)
                if missing is not None
                else values.astype(bool)
            )
        elif missing is not None:
            values = pd.arrays.IntegerArray(values, missing)
        data[name] = values
        if unit:
            units[name] = unit
    frame = pd.DataFrame(data, copy=False)
    frame.attrs["units"] = units
    return frame


def _store_file(path):
    """The store a path names: a file, or a campaign folder's campaign.sqlite."""
    path = _os.fspath(path)
    if _os.path.isdir(path):
        database = _os.path.join(path, "campaign.sqlite")
        if not _os.path.isfile(database):
            raise StoreError(
                f"{path}: a folder without campaign.sqlite: give a run store or a campaign "
                f"database, or merge the campaign first (spinshear merge {path})"
            )
        return database
    return path


class Store:
    """A spinshear store (a run store or a campaign database), open read-only.

    Every table is a pandas DataFrame read by the C++ reader (numpy arrays underneath), its
    rows those of the runs the ``where`` condition selects (all runs when it is None), in the
    order of the runs' keys, each run's rows in the table's key order. ``frame.attrs["units"]``
    maps a column to its unit in reduced units (docs/physics.md §1: a, m, t = t_col); in
    ``summaries`` the unit of ``mean``, ``stderr`` and ``drift`` is the row's ``unit`` column,
    and ``attrs["units"]`` maps each observable to it.
    """

    def __init__(self, path, where=None, seconds=10.0, threads=None):
        self.path = _store_file(path)
        self.condition = where or ""
        self._seconds = seconds
        self.threads = threads
        self._reader = _core.Reader(self.path)
        self._runs = self._reader.matching_runs(self.condition, seconds)
        self._cache = {}

    def __repr__(self):
        where = f", where={self.condition!r}" if self.condition else ""
        return f"spinshear.open({self.path!r}{where}): {len(self._runs)} runs"

    def where(self, condition):
        """The same store with only the runs that satisfy `condition`.

        The condition is one SQL expression on the runs table, the language of the CLI's
        ``--runs`` (e.g. ``"box = 200 AND replica < 2"``), with its guards: a ``;`` or a ``)``
        it did not open is refused, and it is stopped after 10 s (ValueError).
        """
        return Store(self.path, condition, self._seconds, self.threads)

    @property
    def schema_version(self):
        """The store's schema version (PRAGMA user_version)."""
        return self._reader.schema_version

    @property
    def run_keys(self):
        """The keys (runs.run) of the selected runs."""
        return list(self._runs)

    def _table(self, name):
        if name not in self._cache:
            if not self._reader.has_table(name):
                raise StoreError(
                    f"{self.path}: no table {name} (schema version {self.schema_version})"
                )
            self._cache[name] = _frame(self._reader.table(name, self._runs))
        return self._cache[name]

    @property
    def runs(self):
        """The runs table: every parameter (by the registry's column names) and the bookkeeping."""
        return self._table("runs")

    @property
    def summaries(self):
        """Block-average estimates per run and observable: mean, stderr, samples, blocks,
        block_length, correlation_time, converged, unit and the drift test (drift,
        drift_stderr, drift_z, stationary) where the store has it (schema version 7 on)."""
        frame = self._table("summaries")
        frame.attrs["units"] = dict(zip(frame["observable"], frame["unit"]))
        return frame

    @property
    def run_results(self):
        """The scalars of each run's summary that are not block estimates (g0's window, ...)."""
        return self._table("run_results")

    @property
    def samples(self):
        """The observables' time series: one row per sample of each run's window."""
        return self._table("samples")

    @property
    def pair_distribution(self):
        """g(r) of each run: bin, r [a], count, g."""
        return self._table("pair_distribution")

    @property
    def profiles(self):
        """The time-averaged profiles across y of each run."""
        return self._table("profiles")

    @property
    def collisions(self):
        """Every collision of the selected runs as the view collisions_derived shows it
        (docs/schema.md): the pre and post states, theta [rad] and beta, decoded by the C++
        reader from either collision precision; NaN where the view has NULL. Read once (by
        ``read_collisions()`` with the store's ``threads``) and kept."""
        if "collisions" not in self._cache:
            self._cache["collisions"] = self.read_collisions()
        return self._cache["collisions"]

    def read_collisions(self, columns=None, threads=None):
        """The collisions of the selected runs, read now: the columns named in `columns` (in
        that order; None: every column of ``collisions``), the rows those of ``collisions``.

        threads: how many threads decode at once, each on its own read-only connection (None:
        the store's ``threads``, given to ``spinshear.open``; 0 or None there: one per core).
        The frame is the same, element for element and row for row, on any number. The GIL is
        released while they read. An unknown column raises ValueError naming the columns.
        """
        if threads is None:
            threads = self.threads
        if threads is not None and (not isinstance(threads, int) or threads < 0):
            raise ValueError(f"threads: a count of threads >= 0 (0: one per core), got {threads!r}")
        names = [] if columns is None else [columns] if isinstance(columns, str) else list(columns)
        return _frame(self._reader.collisions(self._runs, names, threads or 0))

    def tables(self, theta_bins=30):
        """The tables of ``spinshear tables`` (docs/analysis.md) as DataFrames, by name.

        The per-run table ``runs`` and every figure's tables (``figure1`` ...), made by the
        same analysis from the complete runs that ``where`` selects. ``attrs`` holds
        ``units``, ``descriptions``, ``title``, ``notes`` and ``runs`` (the run ids that fed
        the table). Figures that could not be built are named in ``tables.skipped``.
        """
        key = ("tables", theta_bins)
        if key not in self._cache:
            made = _core.figure_tables([self.path], self.condition, theta_bins)
            frames = _Tables()
            for name, table in made["tables"].items():
                frame = _frame([(c, v, None, u) for c, v, u, _ in table["columns"]])
                frame.attrs["descriptions"] = {c: d for c, _, _, d in table["columns"]}
                frame.attrs["title"] = table["title"]
                frame.attrs["notes"] = list(table["notes"])
                frame.attrs["runs"] = list(table["runs"])
                frames[name] = frame
            frames.skipped = dict(made["skipped"])
            frames.notices = list(made["notices"])
            self._cache[key] = frames
        return self._cache[key]


class _Tables(dict):
    """The figure tables by name; ``skipped`` names the figures not built and why."""

    skipped = {}
    notices = []


def open(path, where=None, threads=None):  # noqa: A001 (the module's verb, as in spinshear.open)
    """Opens a spinshear store read-only: a run store, a campaign database, or a campaign
    folder (its campaign.sqlite). An archive on read-only media opens too.

    where: one SQL condition on the runs table, the language of ``spinshear tables --runs``
    (e.g. ``"nu_requested = 0.7 AND replica < 2"``); None selects every run.

    threads: how many threads read the collisions at once (None or 0: one per core, as
    ``os.cpu_count()`` counts them; 1: the calling thread alone); the frames do not depend on it.

    Raises StoreError (an OSError) naming the file when it is missing or cannot be read,
    NotAStoreError when it is not a spinshear store, ValueError for a bad condition.
    """
    return Store(path, where, threads=threads)


def merge(stores, database):
    """Merges run stores (paths) into the campaign database `database` (created when missing),
    as ``spinshear merge`` does: complete runs only, a run already there is skipped. Returns the
    counts {merged, already_present, not_complete, replaced}."""
    return _core.merge([_os.fspath(s) for s in stores], _os.fspath(database))


# ---- simulate: the registry's parameters as keyword arguments ----

_REGISTRY = _core.parameters()


def _keyword(name):
    """The keyword of a registry parameter: its campaign key with '.' as '_'
    (record.collisions -> record_collisions)."""
    return name.replace(".", "_")


_BY_KEYWORD = {_keyword(p["name"]): p for p in _REGISTRY}


def parameters():
    """The registry's run parameters: keyword, campaign key, option, type, allowed range,
    default, unit and help of each, as a DataFrame."""
    import pandas as pd

    rows = [
        {
            "keyword": _keyword(p["name"]),
            "name": p["name"],
            "option": p["option"],
            "type": p["type"],
            "allowed": p["allowed"],
            "default": p["default"] if p["has_default"] else None,
            "unit": p["unit"],
            "help": p["help"],
        }
        for p in _REGISTRY
    ]
    return pd.DataFrame(rows)


def _text(keyword, value):
    """A keyword's value as the text a command line gives (the registry parses and checks it)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (int, str)):
        return str(value)
    if isinstance(value, _os.PathLike):
        return _os.fspath(value)
    if hasattr(value, "item"):  # a numpy scalar
        return _text(keyword, value.item())
    if isinstance(value, dict):  # a table or fractions: key=value,...
        return ",".join(f"{k}={v}" for k, v in value.items())
    raise ParameterError(f"{keyword}: a number, a flag or a text, got {type(value).__name__}")


def _tqdm_progress():
    try:
        from tqdm import tqdm
    except ImportError:
        return None, None
    bar = tqdm(total=0, unit="step", unit_scale=True, desc="spinshear", file=_sys.stderr)

    def progress(step, total):
        if bar.total != total:
            bar.total = total
        bar.update(step - bar.n)

    return progress, bar


def simulate(*, db=None, progress=None, **parameters):
    # The docstring and signature are generated from the registry below.
    unknown = [k for k in parameters if k not in _BY_KEYWORD]
    if unknown:
        import difflib

        near = difflib.get_close_matches(unknown[0], list(_BY_KEYWORD), n=1)
        hint = f" (did you mean {near[0]}?)" if near else ""
        error = ParameterError(f"unknown parameter {unknown[0]}{hint}")
        error.parameter = unknown[0]
        raise error
    values = {_BY_KEYWORD[k]["name"]: _text(k, v) for k, v in parameters.items() if v is not None}
    bar = None
    if progress is None:
        progress, bar = _tqdm_progress()
    elif progress is False:
        progress = None

    def notice(text):
        print(f"spinshear: {text}", file=_sys.stderr)

    try:
        text = _core.simulate(values, _os.fspath(db) if db is not None else "", progress, notice)
    except ParameterError as error:
        # Named by the keyword the caller typed.
        keyword = _keyword(getattr(error, "parameter", ""))
        if not str(error).startswith(keyword + ":"):
            error.args = (f"{keyword}: {error}",)
        error.parameter = keyword
        raise
    finally:
        if bar is not None:
            bar.close()
    return _json.loads(text)


def _describe(p):
    unit = f" [{p['unit']}]" if p["unit"] else ""
    default = f"; default {p['default']}" if p["has_default"] else ""
    store = "; needs db" if p["needs_store"] else ""
    return f"    {_keyword(p['name'])}{unit}: {p['help']}; {p['allowed']}{default}{store}"


simulate.__doc__ = (
    """Runs one scene, as ``spinshear simulate`` does, and returns what ``simulate --json``
prints (schema_version 2; docs/python.md): the parameters under their JSON keys, every
observable as {mean, stderr, blocks, block_length, converged, unit, stationary, drift, ...},
g0, and ``units``.

Every run parameter of the registry is a keyword argument (the campaign key, '.' written '_');
values are checked as the command line checks them, and a bad one raises ParameterError (a
ValueError) naming the parameter and its allowed range. The engine runs without the GIL.

    db: a store FILE to write the run into (resumable: the same call continues a stopped run);
        collisions, samples and snapshots need it.
    progress: None shows a tqdm bar on stderr when tqdm is installed; a callable is called as
        progress(step, total_steps) about every 1000 steps; False shows nothing.

Ctrl-C (SIGINT) stops the engine at its next sample and raises KeyboardInterrupt (with db, after
saving the checkpoint).

Parameters (unit in brackets):
"""
    + "\n".join(_describe(p) for p in _REGISTRY)
    + "\n"
)
simulate.__signature__ = _inspect.Signature(
    [
        _inspect.Parameter("db", _inspect.Parameter.KEYWORD_ONLY, default=None),
        _inspect.Parameter("progress", _inspect.Parameter.KEYWORD_ONLY, default=None),
    ]
    + [
        _inspect.Parameter(_keyword(p["name"]), _inspect.Parameter.KEYWORD_ONLY, default=None)
        for p in _REGISTRY
    ]
)


# ---- Campaign: plan, run, status, merge and tables of a campaign file ----


def _executable():
    """The spinshear executable whose `run-one` children run a campaign's runs: $SPINSHEAR_EXECUTABLE,
    else the one built beside this module (BUILD/bin/spinshear for BUILD/python/spinshear), else
    the one installed with it (PREFIX/bin/spinshear for PREFIX/lib/python3/dist-packages), else
    spinshear on PATH; it must be of this module's version."""
    import shutil
    import subprocess

    here = _os.path.dirname(_os.path.abspath(__file__))
    given = _os.environ.get("SPINSHEAR_EXECUTABLE")
    candidates = [given] if given else [
        _os.path.join(here, "..", "..", "bin", "spinshear"),
        _os.path.join(here, "..", "..", "..", "..", "bin", "spinshear"),
        shutil.which("spinshear"),
    ]
    for candidate in candidates:
        if candidate and _os.path.isfile(candidate) and _os.access(candidate, _os.X_OK):
            path = _os.path.normpath(candidate)
            version = subprocess.run([path, "--version"], capture_output=True, text=True).stdout
            if __version__ in version:
                return path
            raise RunnerError(
                f"{path} is spinshear {version.strip()!r}, this module is {__version__}: set "
                f"SPINSHEAR_EXECUTABLE to the executable built or installed with the module"
            )
    raise RunnerError(
        "no spinshear executable found for the runs (looked beside the module, in its "
        "prefix's bin/ and on PATH): set SPINSHEAR_EXECUTABLE"
    )


def _tqdm_runs(total):
    try:
        from tqdm import tqdm
    except ImportError:
        return None, None
    bar = tqdm(total=total, unit="run", desc="spinshear run", file=_sys.stderr)

    def progress(report):
        bar.total = report["total"]
        bar.update(report["complete"] - bar.n)
        running = ", ".join(
            f"{run_id} {100.0 * step / total_steps:.0f}%"
            for run_id, step, total_steps, _ in report["running"]
            if total_steps
        )
        bar.set_postfix_str(running, refresh=True)

    return progress, bar


class Campaign:
    """A campaign file (TOML, docs/campaigns.md) and its folder, as the commands see them.

    ``Campaign("campaigns/demo.toml")`` works in the folder ``spinshear run`` uses
    (``campaigns/demo.runs``; ``dir=`` another); ``Campaign(folder)`` takes a campaign folder and
    the copy of its file it keeps (``folder/campaign.toml``). Each method calls the library code
    of the command of its name: ``plan()`` (``spinshear plan``), ``run()`` (``spinshear run``,
    local backend), ``status()`` (``spinshear status``), ``merge()`` (``spinshear merge``) and
    ``tables()`` (``spinshear tables``). A file with problems raises CampaignError, listing them.
    """

    def __init__(self, path, dir=None):  # noqa: A002 (the command's --dir)
        path = _os.fspath(path)
        if _os.path.isdir(path):
            folder = path
            path = _os.path.join(folder, "campaign.toml")
            if not _os.path.isfile(path):
                raise RunnerError(
                    f"{folder}: a folder without campaign.toml: give the campaign file "
                    f"(spinshear.Campaign(FILE, dir={folder!r}))"
                )
            dir = dir or folder
        elif not _os.path.isfile(path):
            raise RunnerError(f"{path}: no such campaign file")
        self.file = path
        self.dir = _os.fspath(dir) if dir is not None else _os.fspath(_core.default_dir(path))

    def __repr__(self):
        return f"spinshear.Campaign({self.file!r}, dir={self.dir!r})"

    @property
    def database(self):
        """The campaign database that run() and merge() write: DIR/campaign.sqlite."""
        return _os.path.join(self.dir, "campaign.sqlite")

    def plan(self, calibration_seconds=0.5, rate=None):
        """The runs the file expands to, as ``spinshear plan`` lists them, as a DataFrame.

        One row per run (in the plan's order): its id, grid block, every stored parameter by
        its column name (nu, mu, gamma_dot, tau, tau_scaled, box, replica, ...), particles,
        steps, particle_steps and estimated_seconds, the cost from a calibration of this
        machine's speed lasting about `calibration_seconds` (or N x steps / `rate`
        particle-steps/s). ``attrs`` holds the totals: ``runs``, ``particle_steps``,
        ``estimated_seconds``, ``grids`` (a DataFrame per grid block), ``warnings``,
        ``auto_warmup_runs`` and ``units``. Runs nothing and writes nothing.
        """
        import pandas as pd

        made = _core.campaign_plan(self.file, calibration_seconds, rate, 0.0)
        frame = pd.DataFrame(made["rows"])
        frame.attrs["units"] = _run_units(frame.columns)
        frame.attrs["units"].update({"steps": "steps", "estimated_seconds": "s"})
        for key in ("name", "description", "seed", "replicas", "runs", "particle_steps",
                    "estimated_seconds", "cost_fixed", "auto_warmup_runs",
                    "auto_warmup_max_extra_seconds", "warnings"):
            frame.attrs[key] = made[key]
        frame.attrs["grids"] = pd.DataFrame(made["grids"])
        return frame

    def run(self, jobs=None, threads_per_run=None, skip_failed=False, progress=None,
            progress_seconds=2.0):
        """Runs every run that is not complete, as ``spinshear run FILE --dir DIR`` does on this
        machine, then merges the complete runs into DIR/campaign.sqlite; returns the report.

        The runs go to the runner's pool of ``spinshear run-one`` child processes (a crash of one
        takes down no other), `jobs` at a time (default: the CPUs this process may use), each
        with `threads_per_run` engine threads (default: its share of the free cores). Complete
        runs are skipped, interrupted ones resume from their checkpoints, failed ones are tried
        again unless `skip_failed`. The executable is the one built or installed with this
        module (or $SPINSHEAR_EXECUTABLE).

        progress: None shows a tqdm bar of the runs on stderr when tqdm is installed; a callable
            is called about every `progress_seconds` with a dict (total, complete, failed,
            queued, waiting, running [(id, step, total_steps, steps_per_second)],
            elapsed_seconds, eta_seconds); False shows nothing.

        Ctrl-C (SIGINT) stops the children at their next checkpoint, merges what is complete
        and raises KeyboardInterrupt; a second run() resumes. The report (a dict) has total,
        already_complete, completed, failed, skipped_failed, interrupted, failures [(id,
        message)], seconds and merge (the merge's counts).
        """
        bar = None
        if progress is None:
            progress, bar = _tqdm_runs(0)
        elif progress is False:
            progress = None
        executable = _executable()

        def event(kind, run_id, message):
            if kind in ("failed", "failed_elsewhere"):
                print(f"spinshear: run {run_id} FAILED: {message}", file=_sys.stderr)

        try:
            report = _core.campaign_run(self.file, self.dir, jobs or 0, threads_per_run or 0,
                                        skip_failed, executable, progress_seconds, progress,
                                        event)
        finally:
            if bar is not None:
                bar.close()
        if report["keyboard_interrupt"]:
            raise KeyboardInterrupt(
                f"spinshear.Campaign.run stopped: {report['completed']} runs completed now, "
                f"{report['interrupted']} interrupted keep their checkpoints in {self.dir}: "
                f"call run() again to continue"
            )
        del report["keyboard_interrupt"]
        return report

    def status(self):
        """Where every run stands, as ``spinshear status`` lists them, as a DataFrame.

        One row per run of the campaign (and per run folder of DIR it does not have): id, state
        (done, running, failed or pending, as the command shows it), reason (why, in words:
        "never started", "interrupted at step S of T; resumes ...", ...),
        steps, total_steps, strain, wall_seconds, sessions, checkpoint, error, drift (a complete
        run's drifting observables), in_campaign, scheduler (on Slurm) and the run's stored
        parameters. ``attrs`` holds ``notes``, ``merged_runs`` (complete runs in the campaign
        database), ``database``, ``units`` and ``summary``, the command's last lines as numbers
        (done, running, failed, interrupted, never_started, not_stationary, percent_done of the
        particle-steps, wall_seconds).
        """
        import pandas as pd

        made = _core.campaign_status(self.file, self.dir)
        frame = pd.DataFrame(made["rows"])
        frame.attrs["units"] = _run_units(frame.columns)
        frame.attrs["units"].update({"steps": "steps", "total_steps": "steps",
                                     "wall_seconds": "s", "strain": "1"})
        frame.attrs["notes"] = list(made["notes"])
        frame.attrs["merged_runs"] = made["merged_runs"]
        frame.attrs["database"] = _os.fspath(made["database"])
        frame.attrs["scheduler_problems"] = list(made["scheduler_problems"])
        frame.attrs["summary"] = {key: made[key] for key in (
            "done", "running", "failed", "interrupted", "never_started", "not_stationary",
            "percent_done", "wall_seconds")}
        return frame

    def merge(self, out=None, prune=False):
        """Merges every complete run of DIR into DIR/campaign.sqlite (or `out`), as ``spinshear
        merge`` does: idempotent; with `prune`, then removes the stores the database holds up to
        date. Returns the counts (merged, already_present, not_complete, running,
        without_store, replaced, superseded, pruned, runs_in_database, errors)."""
        report = _core.campaign_merge(self.dir, _os.fspath(out) if out else "", prune)
        report["database"] = _os.fspath(report["database"])
        return report

    def open(self, where=None):
        """The campaign database, read-only (spinshear.open)."""
        return Store(self.database, where)

    def tables(self, out=None, where=None, theta_bins=30, plot=False):
        """The tables of ``spinshear tables`` from the campaign database.

        Without `out`: the DataFrames by name (``runs``, ``figure1`` ...), as
        ``spinshear.open(database).tables()`` gives them. With `out` (a folder, created when
        missing): the CSV files the command writes there (and with `plot` the gnuplot
        pictures), returned as the list of paths written; what was skipped and why is printed
        on stderr.
        """
        if out is None:
            return self.open(where).tables(theta_bins)
        made = _core.write_tables([self.database], _os.fspath(out), where or "", theta_bins,
                                  plot)
        for message in made["messages"]:
            print(f"spinshear tables: {message}", file=_sys.stderr)
        return [_os.fspath(p) for p in made["written"]]


def _run_units(columns):
    """The registry's units of the run parameters among `columns`."""
    units = {}
    for p in _REGISTRY:
        column = p.get("column") or ""
        if column in columns:
            units[column] = p["unit"] or "1"
    return units
