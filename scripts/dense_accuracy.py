#!/usr/bin/env python3
"""Bias against noise at the dense states of campaigns/accuracy-dense.toml (docs/accuracy.md,
"The dense states, measured again"), from the runs' summaries and their samples' time series:

1. per state and setting, the replica mean of sigma~+, p~, T~ and g0, the replicas' spread
   (standard deviation, %) against the runs' own block-average errors (median, %): a spread much
   larger than the block error means the block error misses a slow fluctuation;
2. the drift after the warm-up: the window-20 runs (warm-up 10, window 20) cut into strain
   blocks of 5, each block's mean relative to the run's last 10 (paired per replica), and the
   crystalline fraction (psi6) of each block;
3. the knobs paired per replica (one trajectory per replica and (dt, L): the window-20 run's
   first strain 10 is the baseline's window, sample for sample);
4. the block error of sigma~+ against the block length (window-20 runs): one that keeps growing
   beyond the block length the summaries chose is a correlation longer than they see.

    scripts/dense_accuracy.py STORE... > dense.md    (campaign.sqlite and/or runs/*/run.sqlite)
"""
import math
import sqlite3
import statistics
import sys

QUANTITIES = [("sigma_plus", "σ̃_+"), ("pressure", "p̃"), ("T_t", "T̃"), ("g0", "g0")]
SCALE = {"sigma_plus": 2, "pressure": 2, "T_t": 2, "g0": 0}  # Bagnold: / gamma_dot^k


def load(files):
    runs = {}
    for db in files:
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        for row in con.execute(
                "SELECT run, run_id, nu_requested, mu, gamma_dot, dt, box, replica, "
                "warmup_steps * dt * gamma_dot, measure_steps * dt * gamma_dot, cpu_seconds "
                "FROM runs WHERE status = 'complete'"):
            run, rid, nu, mu, gd, dt, box, rep, warm, window, cpu = row
            # The same run in two files (a store and the merged database) counts once; the
            # window is not part of a run's identity, so a longer window of the same run (a
            # grown copy, or a store of its own) is another window of one trajectory.
            key = (rid, round(window, 6))
            if key in runs:
                continue
            values = {}
            for o, m, e in con.execute(
                    "SELECT observable, mean, stderr FROM summaries WHERE run = ?", (run,)):
                values[o] = (m, e)
            runs[key] = dict(db=db, run=run, nu=nu, mu=mu, gd=gd, dt=dt, box=box, rep=rep,
                             warm=round(warm, 6), window=round(window, 6), cpu=cpu,
                             values=values)
    return runs


def samples(run, columns):
    con = sqlite3.connect(f"file:{run['db']}?mode=ro", uri=True)
    return con.execute(f"SELECT strain, {', '.join(columns)} FROM samples WHERE run = ? "
                       "ORDER BY step", (run["run"],)).fetchall()


def setting(r):
    return (r["dt"], r["box"], r["warm"], r["window"])


def fmt_pct(x):
    return "—" if x is None or not math.isfinite(x) else f"{x:+.1f}"


def main(files):
    runs = load(files)
    states = sorted({(r["nu"], r["mu"]) for r in runs.values()})
    print("## Replicas: spread against block error\n")
    print("Per setting (Δt, L, warm-up, window): the replica mean, the replicas' standard deviation "
          "in % of it, and the median of the runs' own block-average errors in %; "
          "spread/block ≫ 1 means the block error misses a slow fluctuation.\n")
    print("| state | Δt | L | warm-up | window | runs | CPU s | " +
          " | ".join(f"{s}: mean, spread %, block %" for _, s in QUANTITIES) + " |")
    print("|---|---|---|---|---|---|---|" + "---|" * len(QUANTITIES))
    for nu, mu in states:
        mine = [r for r in runs.values() if r["nu"] == nu and r["mu"] == mu]
        for s in sorted({setting(r) for r in mine}):
            reps = [r for r in mine if setting(r) == s]
            cells = []
            for q, _ in QUANTITIES:
                k = SCALE[q]
                vals = [r["values"][q][0] / r["gd"] ** k for r in reps if q in r["values"]]
                errs = [r["values"][q][1] / abs(r["values"][q][0]) * 100 for r in reps
                        if q in r["values"]]
                if not vals:  # not measured (g0 needs `record gr`)
                    cells.append("—")
                    continue
                mean = statistics.fmean(vals)
                spread = statistics.stdev(vals) / abs(mean) * 100 if len(vals) > 1 else math.nan
                cells.append(f"{mean:.4g}, {spread:.1f}, {statistics.median(errs):.1f}")
            cpu = statistics.fmean(r["cpu"] for r in reps)
            print(f"| ν = {nu:g}, μ = {mu:g} | {s[0]:g} | {s[1]:g} | {s[2]:g} | {s[3]:g} | "
                  f"{len(reps)} | {cpu:.0f} | " + " | ".join(cells) + " |")

    print("\n## Drift after the warm-up (window-20 runs: warm-up 10, strain 10–30)\n")
    print("Mean of each strain block relative to the same run's strain 20–30, in %, "
          "averaged over the replicas ± its standard error (paired); ψ6: crystalline fraction "
          "of the block, replica mean (range).\n")
    print("| state | quantity | 10–15 | 15–20 | 20–25 | 25–30 |")
    print("|---|---|---|---|---|---|")
    edges = [10, 15, 20, 25, 30]
    for nu, mu in states:
        long = [r for r in runs.values() if r["nu"] == nu and r["mu"] == mu and
                abs(r["window"] - 20) < 1e-6 and abs(r["warm"] - 10) < 1e-6]
        if not long:
            continue
        cols = [q for q, _ in QUANTITIES if q != "g0"] + ["crystalline_fraction"]
        per_run = []
        for r in long:
            rows = samples(r, cols)
            blocks = []
            for a, b in zip(edges, edges[1:]):
                sel = [row for row in rows if a <= row[0] < b]
                blocks.append([statistics.fmean(row[1 + i] for row in sel) if sel else math.nan
                               for i in range(len(cols))])
            tail = [row for row in rows if 20 <= row[0] < 30]
            ref = [statistics.fmean(row[1 + i] for row in tail) for i in range(len(cols))]
            per_run.append((blocks, ref))
        for i, q in enumerate(cols):
            cells = []
            for b in range(len(edges) - 1):
                if q == "crystalline_fraction":
                    v = [pr[0][b][i] for pr in per_run]
                    cells.append(f"{statistics.fmean(v):.3f} ({min(v):.3f}–{max(v):.3f})")
                    continue
                d = [(pr[0][b][i] / pr[1][i] - 1) * 100 for pr in per_run]
                se = statistics.stdev(d) / math.sqrt(len(d)) if len(d) > 1 else math.nan
                cells.append(f"{statistics.fmean(d):+.1f} ± {se:.1f}")
            name = dict(QUANTITIES).get(q, "ψ6 fraction")
            print(f"| ν = {nu:g}, μ = {mu:g} ({len(long)} runs) | {name} | " + " | ".join(cells)
                  + " |")

    print("\n## Paired comparisons per replica (same seed, same trajectory up to the knob)\n")
    print("(x_knob − x_baseline)/x_baseline in %, mean over replicas ± standard error of the "
          "paired differences; baseline: Δt 0.02, L 60, warm-up 10, window 10.\n")
    print("| state | knob | " + " | ".join(s for _, s in QUANTITIES) + " |")
    print("|---|---|" + "---|" * len(QUANTITIES))
    base_s = (0.02, 60.0, 10.0, 10.0)
    knobs = {"dt 0.01": (0.01, 60.0, 10.0, 10.0), "warm-up 3": (0.02, 60.0, 3.0, 10.0),
             "L 80": (0.02, 80.0, 10.0, 10.0), "window 20": (0.02, 60.0, 10.0, 20.0)}
    for nu, mu in states:
        mine = [r for r in runs.values() if r["nu"] == nu and r["mu"] == mu]
        base = {r["rep"]: r for r in mine if setting(r) == base_s}
        for label, s in knobs.items():
            other = {r["rep"]: r for r in mine if setting(r) == s}
            reps = sorted(set(base) & set(other))
            if not reps:
                continue
            cells = []
            for q, _ in QUANTITIES:
                d = [(other[k]["values"][q][0] / base[k]["values"][q][0] - 1) * 100 for k in reps
                     if q in other[k]["values"] and q in base[k]["values"]]
                if not d:  # not measured on both sides
                    cells.append("—")
                    continue
                se = statistics.stdev(d) / math.sqrt(len(d)) if len(d) > 1 else math.nan
                cells.append(f"{statistics.fmean(d):+.1f} ± {se:.1f}")
            print(f"| ν = {nu:g}, μ = {mu:g} ({len(reps)} pairs) | {label} | " +
                  " | ".join(cells) + " |")

    print("\n## Block error of σ̃_+ against the block length (window-20 runs, strain 10–30)\n")
    print("Standard error of the window mean from blocks of the given strain, in % of the mean, "
          "replica mean; last column: the summaries' own (block length chosen by the run).\n")
    lengths = [0.25, 0.5, 1, 2, 4]
    print("| state | " + " | ".join(f"blocks of {b:g}" for b in lengths) + " | summaries |")
    print("|---|" + "---|" * (len(lengths) + 1))
    for nu, mu in states:
        long = [r for r in runs.values() if r["nu"] == nu and r["mu"] == mu and
                abs(r["window"] - 20) < 1e-6 and abs(r["warm"] - 10) < 1e-6]
        if not long:
            continue
        table = []
        for r in long:
            rows = samples(r, ["sigma_plus"])
            x = [row[1] for row in rows]
            per_strain = len(x) / r["window"]
            m = statistics.fmean(x)
            errors = []
            for b in lengths:
                n = max(1, int(round(b * per_strain)))
                means = [statistics.fmean(x[i * n:(i + 1) * n]) for i in range(len(x) // n)]
                errors.append(statistics.stdev(means) / math.sqrt(len(means)) / abs(m) * 100)
            v = r["values"]["sigma_plus"]
            errors.append(v[1] / abs(v[0]) * 100)
            table.append(errors)
        cells = [f"{statistics.fmean(t[i] for t in table):.1f}" for i in range(len(lengths) + 1)]
        print(f"| ν = {nu:g}, μ = {mu:g} ({len(long)} runs) | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
