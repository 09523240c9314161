#!/usr/bin/env python3
"""Compares a fast study's runs with the accuracy campaign's reference runs at the states both
have (docs/accuracy.md): per quantity, the fast run's value and its deviation from the replica
mean of each reference setting of that state (the most accurate Δt, box, window and warm-up),
± the noise of that difference: the fast run's block error, or the reference runs' spread scaled
to its window and box when that is larger, with the reference mean's standard error.

    scripts/compare_fast_study.py FAST.sqlite ACCURACY.sqlite > comparison.md

FAST and ACCURACY are each a campaign database or a campaign folder (a campaign run with
`merge = false`): a folder is read as `spinshear tables DIR` reads it, from its run stores
(runs/<id>/run.sqlite) and, for pruned runs, the database their pruned.txt names.

Each deviation gets a verdict against the tolerance the fast study was planned to (--tolerance,
--confidence K of `spinshear plan`): "ok" when it lies within the tolerance, "ok (ref noise)"
when it lies within the tolerance plus K standard errors of the reference mean (the reference
only estimates the exact value), "MISS" otherwise; the counts close the table.

With --fits FAST.json REFERENCE.json (`spinshear fit DB --json` of each, with the same --runs
selection), it then prints, per (ν, μ) sweep that both fitted, β_eff and the coefficients of
the stress and dissipation fits of figures 5-8.
"""
import argparse
import glob
import json
import math
import os
import sqlite3

QUANTITIES = [("sigma_plus", "σ̃_+"), ("sigma_minus", "σ̃_−"), ("pressure", "p̃"),
              ("Phi", "Φ̃"), ("T_t", "T̃"), ("g0", "g0")]


def stores(path):
    """The files that hold a campaign's runs: the database itself, or a folder's run stores in
    the order of their ids, then the databases its pruned runs name (each once)."""
    if not os.path.isdir(path):
        return [path]
    files, databases = [], []
    for run_dir in sorted(glob.glob(os.path.join(path, "runs", "*"))):
        store, pruned = os.path.join(run_dir, "run.sqlite"), os.path.join(run_dir, "pruned.txt")
        if os.path.exists(store):
            files.append(store)
        elif os.path.exists(pruned):
            with open(pruned) as f:
                line = f.readline().rstrip("\n")
            if line.startswith("database "):
                named = line[len("database "):]
                database = named if os.path.isabs(named) else os.path.join(path, named)
                if database not in databases:
                    databases.append(database)
    if not files and not databases:
        raise SystemExit(f"{path}: the campaign folder holds no run store (runs/<id>/run.sqlite)")
    return files + databases


def runs(path):
    out, seen = [], set()
    for db in stores(path):
        out.extend(runs_of_store(db, seen))
    return out


def runs_of_store(db, seen):
    """The complete sheared runs of one store whose run_id was not read before (a run with its
    own store is read from it, not again from a database that also holds it)."""
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    rows = con.execute(
        "SELECT run, run_id, nu_requested, mu, gamma_dot, coalesce(tau_scaled, 0), dt, box, "
        "measure_steps * dt * gamma_dot, warmup_steps * dt * gamma_dot, cpu_seconds "
        "FROM runs WHERE status = 'complete' AND gamma_dot > 0").fetchall()
    out = []
    for run, run_id, nu, mu, gd, ts, dt, box, window, warmup, cpu in rows:
        if run_id in seen:
            continue
        seen.add(run_id)
        values = {o: (m, e) for o, m, e in con.execute(
            "SELECT observable, mean_tilde, stderr_tilde FROM summaries_bagnold WHERE run = ?",
            (run,))}
        out.append(dict(nu=nu, mu=mu, gd=gd, ts=ts, dt=dt, box=box, window=window,
                        warmup=warmup, cpu=cpu, values=values))
    con.close()
    return out


def same(a, b):
    return abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-300)


def main(fast_db, accuracy_db, tolerance, confidence):
    fast, accuracy = runs(fast_db), runs(accuracy_db)
    verdicts = {"ok": 0, "ok (ref noise)": 0, "MISS": 0}
    print("| state | reference | " + " | ".join(s for _, s in QUANTITIES) + " |")
    print("|---|---|" + "---|" * len(QUANTITIES))
    for f in fast:
        state = [a for a in accuracy if same(a["nu"], f["nu"]) and same(a["mu"], f["mu"])
                 and same(a["gd"], f["gd"]) and same(a["ts"], f["ts"])]
        if not state:
            continue
        # The most accurate value of each knob among the state's runs, and its replicas.
        references = {
            "dt": min(a["dt"] for a in state), "box": max(a["box"] for a in state),
            "window": max(a["window"] for a in state), "warmup": max(a["warmup"] for a in state)}
        label = (f"nu = {f['nu']:g}, mu = {f['mu']:g}, tau_scaled = {f['ts']:g}: fast run "
                 f"(dt {f['dt']:g}, L {f['box']:g}, warm-up {f['warmup']:.3g}, window "
                 f"{f['window']:.3g}, {f['cpu']:.0f} CPU s)")
        cells = []
        for key, _ in QUANTITIES:
            m, e = f["values"].get(key, (float("nan"), float("nan")))
            cells.append(f"{m:.4g} ± {e:.2g}")
        print(f"| {label} | — | " + " | ".join(cells) + " |")
        varied = {knob: best for knob, best in references.items()
                  if not all(same(a[knob], best) for a in state)}
        # A reference campaign of one setting (paper-2011-references.toml) varies no knob: its
        # runs are one reference.
        for knob, best in (varied or {"all": None}).items():
            chosen = state if best is None else [a for a in state if same(a[knob], best)]
            cells = []
            for key, _ in QUANTITIES:
                ref = [a["values"][key][0] for a in chosen if key in a["values"]]
                fm, fe = f["values"].get(key, (float("nan"), float("nan")))
                if not ref or not math.isfinite(fm):
                    cells.append("—")
                    continue
                mean = sum(ref) / len(ref)
                spread = (math.sqrt(sum((x - mean) ** 2 for x in ref) / (len(ref) - 1))
                          if len(ref) > 1 else float("nan"))
                # A single run's block error misses slow fluctuations at the densest states
                # (docs/accuracy.md): the fast run's noise is at least the reference runs'
                # spread, scaled to the fast run's window and box (1/sqrt(W L^2)).
                ref_run = chosen[0]
                single = spread * math.sqrt(ref_run["window"] * ref_run["box"] ** 2 /
                                            (f["window"] * f["box"] ** 2))
                fast_noise = max(fe, single) if math.isfinite(single) else fe
                if len(ref) > 1:
                    ref_error = spread / math.sqrt(len(ref))
                    noise = math.hypot(fast_noise, ref_error)
                else:  # one reference run (a torque point): the two runs' block errors
                    ref_error = chosen[0]["values"][key][1]
                    noise = math.hypot(fe, ref_error)
                # Zero within noise (σ̃_− without torque): no relative deviation to speak of.
                if abs(mean) <= 5 * ref_error or noise >= abs(mean):
                    cells.append(f"{mean:.4g} (zero within noise)")
                else:
                    deviation = abs(fm - mean) / abs(mean)
                    verdict = ("ok" if deviation <= tolerance else
                               "ok (ref noise)" if deviation <= tolerance + confidence *
                               ref_error / abs(mean) else "MISS")
                    verdicts[verdict] += 1
                    cells.append(f"{mean:.4g}: {100 * (fm - mean) / abs(mean):+.1f} ± "
                                 f"{100 * noise / abs(mean):.1f} % {verdict}")
            what = (f"{knob} {best:.3g}, " if best is not None else
                    f"dt {chosen[0]['dt']:g}, L {chosen[0]['box']:g}, warm-up "
                    f"{chosen[0]['warmup']:.3g}, window {chosen[0]['window']:.3g}, ")
            print(f"| | {knob} reference ({what}{len(chosen)} runs) | " + " | ".join(cells) + " |")
    print(f"\nAgainst {100 * tolerance:g} % at {confidence:g} standard error(s) of the reference: "
          + ", ".join(f"{n} {v}" for v, n in verdicts.items()) + ".")


# The coefficients of a sweep's fits (figures 5-8): (group, key, error key, label).
COEFFICIENTS = [("sigma_plus", "A_plus", "A_plus_error", "A_+ (σ̃_+ at r = 0)"),
                ("sigma_plus", "B_plus", "B_plus_error", "B_+ (σ̃_+ ∝ r²)"),
                ("sigma_minus", "A_minus", "A_minus_error", "A_− (σ̃_− = A_− r)"),
                ("dissipation", "A", "A_error", "A (Φ̃ at r = 0)"),
                ("dissipation", "B", "B_error", "B (Φ̃ ∝ r²)")]


def compare_fits(fast_json, reference_json):
    """Per (ν, μ) sweep that both fitted with more than two sheared points: β_eff and the
    coefficients of the stress and dissipation fits, fast against reference, each difference
    ± the two fits' standard errors combined (δβ is each β_eff fit's misfit width)."""
    def series(path):
        with open(path, encoding="utf-8") as f:
            return {(s["nu_requested"], s["mu"]): s for s in json.load(f)["series"]
                    if s["sheared_points"] > 2}
    fast, reference = series(fast_json), series(reference_json)

    def cell(x, ex, y, ey):
        noise = math.hypot(ex, ey)
        return (f"{x:.4g} / {y:.4g}: {100 * (x - y) / abs(y):+.1f} ± "
                f"{100 * noise / abs(y):.1f} %")
    print()
    print("| sweep (points) | β_eff, fast / reference (δβ) | "
          + " | ".join(label for *_, label in COEFFICIENTS) + " |")
    print("|---|---|" + "---|" * len(COEFFICIENTS))
    for key in sorted(fast.keys() & reference.keys()):
        f, r = fast[key], reference[key]
        fb, rb = f["beta_eff"], r["beta_eff"]
        if fb.get("error") is None or rb.get("error") is None:
            beta = f"{fb['value']:.4f} / {rb['value']:.4f} (a fit on its bound)"
        else:
            beta = (cell(fb["value"], fb["error"], rb["value"], rb["error"])
                    + f" ({fb['delta_beta']:.2g})")
        cells = [cell(f[g][k], f[g][e], r[g][k], r[g][e]) for g, k, e, _ in COEFFICIENTS]
        print(f"| ν = {key[0]:g}, μ = {key[1]:g} ({f['sheared_points']} / "
              f"{r['sheared_points']}) | {beta} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("fast")
    parser.add_argument("reference")
    parser.add_argument("--fits", nargs=2, metavar=("FAST.json", "REFERENCE.json"))
    parser.add_argument("--tolerance", type=float, default=0.05,
                        help="the relative tolerance of the per-point quantities (0.05)")
    parser.add_argument("--confidence", type=float, default=1.0,
                        help="standard errors of the reference allowed beyond it (plan's K)")
    arguments = parser.parse_args()
    main(arguments.fast, arguments.reference, arguments.tolerance, arguments.confidence)
    if arguments.fits:
        compare_fits(*arguments.fits)
