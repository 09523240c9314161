#!/usr/bin/python3
"""Reading every collision of a study into a pandas DataFrame: spinshear.open(db).collisions
(the C++ reader into numpy arrays) against the SQL recipe of docs/python.md,
pandas.read_sql_query("SELECT * FROM collisions_derived", ...), on the same campaign database.
Prints one table: rows, seconds (median of the repeats, the two reads alternated so that both
see the same load: module, recipe, module, recipe, module at the defaults), rows per second and
the ratio. The module reads on one thread per core (--threads N to choose).

    bench/python_collisions.sh [DB]     (builds the release tree, sets PYTHONPATH, runs this)
    python_collisions.py --make DIR     makes the study first (one run at nu = 0.8, mu = 0.3,
                                        box 100a, strain 15: 822,723 collisions, about 90 s of
                                        one core), then reads DIR/campaign.sqlite

The study is made with spinshear.simulate (record_collisions) and spinshear.merge. Timings are
wall clock of this process on a machine that may be shared: the table states the load average.
"""

import argparse
import os
import sqlite3
import statistics
import sys
import time

import pandas as pd

import spinshear

STUDY = dict(nu=0.8, mu=0.3, gamma_dot=1e-2, box=100.0, dt=0.01, warmup_strain=0.5,
             measure_strain=15.0, sample_interval=100)


def make_study(folder):
    os.makedirs(folder, exist_ok=True)
    stores = []
    # One run (a store already complete is read back, not run again); other seeds of this dense
    # state at this shear rate stopped on the overlap limit in the warm-up (2026-12-24).
    for k, seed in enumerate((None,)):
        store = os.path.join(folder, f"run{k}.sqlite")
        result = spinshear.simulate(**STUDY, seed=seed, record_collisions=True, db=store)
        print(f"seed {seed or 'default'}: {result['collisions']} collisions in "
              f"{result['wall_seconds']:.0f} s", file=sys.stderr)
        stores.append(store)
    database = os.path.join(folder, "campaign.sqlite")
    spinshear.merge(stores, database)
    return database


def timed(read, seconds):
    """One read, its time appended to `seconds`; returns the rows it read."""
    start = time.perf_counter()
    frame = read()
    seconds.append(time.perf_counter() - start)
    rows = len(frame)
    del frame
    return rows


def alternated(module, recipe, repeats, sql_repeats):
    """The two reads in turn (module, recipe, module, ...), so that both see the same load:
    `repeats` of the module's, `sql_repeats` of the recipe's between them."""
    ours, theirs = [], []
    rows = [0, 0]
    for k in range(max(repeats, sql_repeats)):
        if k < repeats:
            rows[0] = timed(module, ours)
        if k < sql_repeats:
            rows[1] = timed(recipe, theirs)
    return (rows[0], statistics.median(ours), ours), (rows[1], statistics.median(theirs), theirs)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("db", nargs="?", help="a campaign database (or a run store)")
    parser.add_argument("--make", metavar="DIR", help="make the study in DIR first")
    parser.add_argument("--repeats", type=int, default=3, help="of the module's read (default 3)")
    parser.add_argument("--sql-repeats", type=int, default=2,
                        help="of the read_sql recipe (default 2: it takes minutes)")
    parser.add_argument("--threads", type=int, default=None,
                        help="of the module's read (default: spinshear.open's, one per core)")
    args = parser.parse_args()
    if bool(args.db) == bool(args.make):
        parser.error("give a DB or --make DIR")
    database = make_study(args.make) if args.make else args.db

    def module():
        return spinshear.open(database, threads=args.threads).collisions

    def recipe():
        with sqlite3.connect(f"file:{database}?mode=ro", uri=True) as db:
            return pd.read_sql_query("SELECT * FROM collisions_derived", db)

    load_before = os.getloadavg()
    ours, theirs = alternated(module, recipe, args.repeats, args.sql_repeats)
    load = os.getloadavg()
    threads = args.threads or os.cpu_count()
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, spinshear "
          f"{spinshear.__version__}, {os.cpu_count()} cores, the module's read on {threads} "
          f"thread(s); load average {load_before[0]:.2f} before, "
          f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} after; the reads alternated")
    print(f"# {database} ({os.path.getsize(database) / 2**30:.2f} GiB)")
    print(f"{'method':<58} {'rows':>10} {'seconds':>9} {'rows/s':>12} {'ratio':>7}")
    for name, (rows, median, _) in (
        ("spinshear.open(db).collisions", ours),
        ('pandas.read_sql_query("SELECT * FROM collisions_derived")', theirs),
    ):
        print(f"{name:<58} {rows:>10} {median:>9.2f} {rows / median:>12.3g} "
              f"{median / ours[1]:>7.1f}")
    print(f"# every time (s): module {', '.join(f'{s:.2f}' for s in ours[2])}; read_sql "
          f"{', '.join(f'{s:.2f}' for s in theirs[2])}")
    if ours[0] != theirs[0]:
        raise SystemExit(f"the two reads disagree: {ours[0]} and {theirs[0]} rows")


if __name__ == "__main__":
    main()
