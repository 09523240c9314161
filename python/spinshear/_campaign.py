"""spinshear.Campaign: plan, run, status, merge and tables of a campaign file, on the library code
of the commands of the same names (docs/python.md). Imported by the package's __init__."""

import os as _os
import sys as _sys

from spinshear import _core
from spinshear import (  # the package, defined first
    Store, _REGISTRY, __version__, RunnerError, _figure_tables)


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
            progress_seconds=2.0, merge=None):
        """Runs every run that is not complete, as ``spinshear run FILE --dir DIR`` does on this
        machine, then merges the complete runs into DIR/campaign.sqlite; returns the report.

        merge: None follows the campaign file's ``merge`` key (default true); True or False
            merges or does not whatever the file says (``run --merge`` / ``--no-merge``).
            Without a merge, tables() and status() read the folder, and the report's merge is
            None; merge() makes the database later.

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
        message)], seconds and merge (the merge's counts, or None when not merged).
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
                                        event, merge)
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
        """The tables of ``spinshear tables DIR``: from the folder's run stores, merged or not
        (the same values as from the merged database, which may lag a run grown since).

        Without `out`: the DataFrames by name (``runs``, ``figure1`` ...), as
        ``spinshear.open(database).tables()`` gives them. With `out` (a folder, created when
        missing): the CSV files the command writes there (and with `plot` the gnuplot
        pictures), returned as the list of paths written; what was skipped and why is printed
        on stderr.
        """
        sources = [_os.fspath(f) for f in _core.campaign_table_sources(self.dir)]
        if out is None:
            return _figure_tables(sources, where or "", theta_bins)
        made = _core.write_tables(sources, _os.fspath(out), where or "", theta_bins, plot,
                                  [self.dir])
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
