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
            self._cache[key] = _figure_tables([self.path], self.condition, theta_bins)
        return self._cache[key]


def _figure_tables(files, condition, theta_bins):
    """The tables of ``spinshear tables`` of these store files, as DataFrames by name."""
    made = _core.figure_tables(files, condition, theta_bins)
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
    return frames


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


# Campaign: plan, run, status, merge and tables of a campaign file (its own file for length).
from spinshear._campaign import Campaign  # noqa: E402 (it uses Store and the registry above)
Campaign.__module__ = "spinshear"
