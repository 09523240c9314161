#!/usr/bin/env python3
"""The contact statistics of sheared runs against the shear rate in units of the contact time
(docs/physics.md §13, campaigns/contact-shear-rate.toml): per run, gamma_dot t_col, the
coordination number Z, the interference number n_int (its mean and the fraction of isolated
binary collisions, n_int = 0), the contact value g0 with its window and the contact peak's half
width, the Enskog estimate of g0 from the collision rate, the collisions' largest overlap and
contact time, and sigma~_+ and T~ (Bagnold-scaled, for comparison), as one Markdown table.

    scripts/contact_statistics.py STORE... > table.md    (campaign.sqlite and/or run stores)

Only Python's standard library: the stores are read with sqlite3.
"""
import math
import sqlite3
import sys


def summary(con, run, observable):
    row = con.execute(
        "SELECT mean, stderr FROM summaries WHERE run = ? AND observable = ?",
        (run, observable),
    ).fetchone()
    return row if row else (None, None)


def rows(files):
    out = []
    for db in files:
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        runs = con.execute(
            "SELECT r.run, r.nu_requested, r.mu, r.gamma_dot, r.tau, r.box, r.dt, r.N, "
            "r.measure_steps, x.g0_window, x.g0_peak_width FROM runs AS r "
            "JOIN run_results AS x ON x.run = r.run WHERE r.status = 'complete' "
            "AND r.gamma_dot > 0 AND r.record_collisions = 1 ORDER BY r.nu_requested, r.gamma_dot"
        ).fetchall()
        for run, nu, mu, gamma_dot, tau, box, dt, n, measure_steps, window, width in runs:
            count, n_int, isolated, overlap, duration = con.execute(
                "SELECT count(*), avg(interference), avg(interference = 0), avg(max_overlap), "
                "avg(last_step - first_step + 1) FROM collisions WHERE run = ? AND complete = 1",
                (run,),
            ).fetchone()
            if count == 0:  # no complete collision in the window: nothing to average
                continue
            all_collisions = con.execute(
                "SELECT count(*) FROM collisions WHERE run = ?", (run,)
            ).fetchone()[0]
            z, z_err = summary(con, run, "Z")
            g0, g0_err = summary(con, run, "g0")
            g0_fit, _ = summary(con, run, "g0_fit")
            t_t, _ = summary(con, run, "T_t")
            sigma, sigma_err = summary(con, run, "sigma_plus")
            stationary = con.execute(
                "SELECT stationary FROM run_stationarity WHERE run = ?", (run,)
            ).fetchone()[0]
            # Enskog (physics.md §13): collisions / (N t) = n (2a) g0 sqrt(pi T_t / m), a = m = 1.
            window_time = measure_steps * dt
            density = n / (box * box)
            enskog = (all_collisions / (n * window_time)) / (
                density * 2.0 * math.sqrt(math.pi * t_t)
            )
            out.append(
                {
                    "nu": nu,
                    "mu": mu,
                    "tau": tau,
                    "box": box,
                    "rate": gamma_dot,  # t_col = 1: gamma_dot t_col = gamma_dot
                    "Z": (z, z_err),
                    "n_int": n_int,
                    "isolated": isolated,
                    "g0": (g0, g0_err),
                    "g0_fit": g0_fit,
                    "window": window,
                    "width": width,
                    "enskog": enskog,
                    "overlap": overlap,
                    "duration": duration * dt,
                    "sigma": (sigma / gamma_dot**2, sigma_err / gamma_dot**2),
                    "T": t_t / gamma_dot**2,
                    "collisions": count,
                    "stationary": stationary,
                }
            )
        con.close()
    return out


def main(files):
    if not files:
        sys.exit(__doc__)
    table = rows(files)
    if not table:
        sys.exit("no complete sheared run with recorded collisions in " + ", ".join(files))
    print(
        "| ν | γ̇ t_col | Z | ⟨n_int⟩ | n_int = 0 | g0 | g0 window [a] | peak half width [a] "
        "| g0 (Enskog) | g0_fit (w = 0.1a) | ⟨l_max⟩ [a] | contact time [t_col] | σ̃_+ | T̃ "
        "| stationary |"
    )
    print("|" + "---|" * 15)
    for r in table:
        width = f"{r['width']:.3g}" if r["width"] is not None else "—"
        print(
            f"| {r['nu']:g} | {r['rate'] * 1e3:g}e-3 | {r['Z'][0]:.3f} ± {r['Z'][1]:.3f} "
            f"| {r['n_int']:.2f} | {100 * r['isolated']:.0f} % "
            f"| {r['g0'][0]:.1f} ± {r['g0'][1]:.1f} | {r['window']:.3g} | {width} "
            f"| {r['enskog']:.1f} | {r['g0_fit']:.1f} | {r['overlap']:.4f} | {r['duration']:.2f} "
            f"| {r['sigma'][0]:.1f} ± {r['sigma'][1]:.1f} | {r['T']:.2f} "
            f"| {'yes' if r['stationary'] == 1 else 'no' if r['stationary'] == 0 else '—'} |"
        )
    print()
    torques = "tau = 0 only" if all(r["tau"] == 0 for r in table) else "with torque runs"
    print(
        "mu = "
        + ", ".join(sorted({f"{r['mu']:g}" for r in table}))
        + "; box = "
        + ", ".join(sorted({f"{r['box']:g}" for r in table}))
        + "a; "
        + torques
    )


if __name__ == "__main__":
    main(sys.argv[1:])
