#!/usr/bin/env python3
"""Are two spinshear builds the same science? Runs both on the same inputs and compares.

    scripts/identity_check.py OLD_BINARY NEW_BINARY [--work DIR] [--no-reference]

For each binary it runs
  - `simulate --json` of the reference scene (the simulate defaults: nu 0.7, mu 0.3,
    gamma_dot 1e-3, L 200, N = 8913; about a minute), unless --no-reference, and
  - the demo campaign (campaigns/demo.toml, 8 small runs with collisions, samples and g(r)),
and then compares
  - the JSON summaries key by key, every key but the timing ones (wall_seconds,
    particle_steps_per_second) and schema_version, which a migration may raise;
  - every run store of the demo, table and view by table and view, on the columns both stores
    have, every row (sorted), except the runs table's bookkeeping (code version, host, clock
    times, wall and CPU seconds, rates), the checkpoints (their blobs are not science) and the
    raw rows of samples and collisions, which their views show decoded.
A column or key that only one side has is listed, not counted as a difference: a change may add
observables. Exits 0 when everything both sides have is identical to the bit, 1 otherwise.
"""

import argparse
import json
import os
import pathlib
import shutil
import sqlite3
import subprocess
import sys

TIMING_KEYS = {"wall_seconds", "particle_steps_per_second", "schema_version"}
BOOKKEEPING_COLUMNS = {
    "run",
    "code_version",
    "host",
    "started_at",
    "finished_at",
    "sessions",
    "wall_seconds",
    "particle_steps_per_second",
    "cpu_seconds",
}
# Checkpoints and snapshots are engine state, not results; the row tables of samples and
# collisions are compared through their views, which show every stored value decoded (their raw
# columns change with the schema version: one value, one difference).
SKIPPED_TABLES = {"checkpoints", "snapshots", "sample_rows", "collision_rows",
                  "collision_rows_double"}
ROOT = pathlib.Path(__file__).resolve().parent.parent


def run(binary, work, reference):
    work.mkdir(parents=True, exist_ok=True)
    result = {}
    if reference:
        out = subprocess.run([binary, "simulate", "--json", "--quiet"], check=True,
                             capture_output=True, text=True).stdout
        result["json"] = json.loads(out)
        (work / "reference.json").write_text(out)
    demo = work / "demo"
    if demo.exists():
        shutil.rmtree(demo)
    subprocess.run([binary, "run", str(ROOT / "campaigns" / "demo.toml"), "--dir", str(demo),
                    "--jobs", "2"], check=True, capture_output=True, text=True)
    result["stores"] = {p.parent.name: p for p in sorted((demo / "runs").glob("*/run.sqlite"))}
    return result


def columns(db, table):
    return [row[1] for row in db.execute(f'PRAGMA table_info("{table}")')]


def tables(db):
    """What one can SELECT from: the tables, and the views (samples is one from schema version
    13 on, collisions from 8), so that a value a view derives is compared as the user sees it."""
    return {row[0] for row in
            db.execute("SELECT name FROM sqlite_master WHERE type IN ('table', 'view')")}


def compare_json(old, new, report, where="json"):
    """Key by key, into nested objects (the units, the estimates), so that a key only one side
    has is listed wherever it sits and not counted as a difference."""
    differences = 0
    for key in sorted(set(old) | set(new)):
        if key in TIMING_KEYS:
            continue
        if key not in old or key not in new:
            report.append(f"{where}: key {key!r} only in {'new' if key in new else 'old'}")
            continue
        if isinstance(old[key], dict) and isinstance(new[key], dict):
            differences += compare_json(old[key], new[key], report, f"{where}.{key}")
        elif old[key] != new[key]:
            differences += 1
            report.append(f"{where}: {key}: {old[key]!r} != {new[key]!r}")
    return differences


def compare_store(run_id, old_path, new_path, report):
    differences = 0
    old, new = sqlite3.connect(old_path), sqlite3.connect(new_path)
    for table in sorted(tables(old) | tables(new)):
        if table in SKIPPED_TABLES:
            continue
        if table not in tables(old) or table not in tables(new):
            report.append(f"{run_id}: table {table} only in {'new' if table in tables(new) else 'old'}")
            continue
        old_columns, new_columns = columns(old, table), columns(new, table)
        shared = [c for c in old_columns if c in new_columns]
        shared = [c for c in shared if c not in BOOKKEEPING_COLUMNS]
        for c in sorted(set(old_columns) ^ set(new_columns)):
            report.append(f"{run_id}: {table}.{c} only in {'new' if c in new_columns else 'old'}")
        if not shared:
            continue
        listed = ", ".join(f'"{c}"' for c in shared)
        query = f'SELECT {listed} FROM "{table}" ORDER BY {listed}'
        old_rows, new_rows = old.execute(query).fetchall(), new.execute(query).fetchall()
        if old_rows != new_rows:
            differences += 1
            report.append(f"{run_id}: {table}: {len(old_rows)} rows old, {len(new_rows)} new, "
                          "contents differ")
            for a, b in zip(old_rows, new_rows):
                if a != b:
                    report.append(f"    first differing row: {a} != {b}")
                    break
        else:
            report.append(f"{run_id}: {table}: {len(old_rows)} rows identical")
    return differences


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--work", default="/tmp/spinshear-identity")
    parser.add_argument("--no-reference", action="store_true",
                        help="skip the reference scene's simulate --json (about a minute each)")
    args = parser.parse_args()
    work = pathlib.Path(args.work)
    old = run(os.path.abspath(args.old), work / "old", not args.no_reference)
    new = run(os.path.abspath(args.new), work / "new", not args.no_reference)
    report, differences = [], 0
    if "json" in old:
        differences += compare_json(old["json"], new["json"], report)
    if set(old["stores"]) != set(new["stores"]):
        differences += 1
        report.append(f"run ids differ: {sorted(old['stores'])} != {sorted(new['stores'])}")
    for run_id in sorted(set(old["stores"]) & set(new["stores"])):
        differences += compare_store(run_id, old["stores"][run_id], new["stores"][run_id], report)
    print("\n".join(report))
    print(f"identity: {'IDENTICAL' if differences == 0 else f'{differences} DIFFERENCES'}")
    return 0 if differences == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
