#!/usr/bin/env python3
"""Python peer of the tension crate's solvers of eq 5: scipy's solve_ivp.

Integrates du/dt = -k'' u - (1 + u) kappa'(T) dT/dt,
kappa' = kappa_F (1 - phi_s) + kappa_S phi_s - dA dphi_s/dT,
for 70 wt% DPPC, 0.3 C/min from 40 to 22 C, D = 30 um and 1 um, with phi_s(T) from the table
that `cargo run --release -p tension --example peer_tables -- tension/peer/data` writes
(cubic Hermite interpolation of phi_s and its tabulated derivative on every smooth piece; phi_s = 0
above the liquidus). Like the crate's driver it restarts at every breakpoint of the right-hand
side (liquidus entry, knots of the liquidus model). Error: max over the output rows of
|tau - tau_ref| / max |tau_ref| and the relative error at the end, against the crate's
convolution solver at rtol 1e-13.

Usage: python3 tension/peer/solve_ivp.py [tension/peer/data]   (needs numpy and scipy; the Rust
build and tests never need Python)
"""

import csv
import json
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicHermiteSpline

METHODS = ["Radau", "BDF", "LSODA", "RK45", "DOP853"]
TOLERANCES = [1e-6, 1e-9]


def load(data_dir):
    meta = json.loads((data_dir / "problem.json").read_text())
    pieces = {}
    with open(data_dir / "phi.csv", newline="") as f:
        for row in csv.DictReader(f):
            pieces.setdefault(int(row["piece"]), []).append(
                (float(row["temperature_c"]), float(row["phi"]), float(row["dphi_dt_per_c"]))
            )
    splines = []
    for k in sorted(pieces):
        t, p, d = (np.array(c) for c in zip(*sorted(pieces[k])))
        splines.append(CubicHermiteSpline(t, p, d))
    return meta, splines


def reference(data_dir, name):
    with open(data_dir / name, newline="") as f:
        rows = [(float(r["time_s"]), float(r["tension_mn_per_m"])) for r in csv.DictReader(f)]
    return np.array([r[0] for r in rows]), np.array([r[1] for r in rows])


def solve(meta, splines, case, method, rtol, t_out):
    """Integrate segment by segment; returns (tau at t_out, steps, nfev, njev)."""
    k = case["k_double_prime_per_s"]
    kf, ks, da = meta["kappa_fluid_per_c"], meta["kappa_solid_per_c"], meta["area_change_fluid_to_solid"]
    t0c, rate = meta["start_c"], meta["rate_c_per_s"]
    segs = case["segment_times_s"]
    u0, steps, nfev, njev = 0.0, 0, 0, 0
    u_out = np.full(len(t_out), np.nan)
    for i, (a, b) in enumerate(zip(segs[:-1], segs[1:])):
        if i == 0:  # above the liquidus: phi_s = 0
            def g(t):
                return kf * rate
        else:
            sp, dsp = splines[i - 1], splines[i - 1].derivative()

            def g(t, sp=sp, dsp=dsp):
                temp = t0c + rate * t
                phi = sp(temp)
                return (kf * (1.0 - phi) + ks * phi - da * dsp(temp)) * rate

        def f(t, y, g=g):
            return [-k * y[0] - (1.0 + y[0]) * g(t)]

        def jac(t, y, g=g):
            return [[-k - g(t)]]

        kw = {"jac": jac} if method in ("Radau", "BDF", "LSODA") else {}
        sol = solve_ivp(f, (a, b), [u0], method=method, rtol=rtol, atol=1e-3 * rtol,
                        dense_output=True, **kw)
        if not sol.success:
            raise RuntimeError(f"{method} failed on [{a}, {b}]: {sol.message}")
        steps += len(sol.sol.ts) - 1
        nfev += sol.nfev
        njev += sol.njev
        inside = (t_out >= a) & (t_out <= b)
        u_out[inside] = sol.sol(t_out[inside])[0]
        u0 = sol.y[0, -1]
    return meta["area_modulus_mn_per_m"] * u_out, steps, nfev, njev


def best_time(fn, min_s=0.2, batches=3):
    best = float("inf")
    for _ in range(batches):
        start, n = time.perf_counter(), 0
        while n == 0 or time.perf_counter() - start < min_s:
            fn()
            n += 1
        best = min(best, (time.perf_counter() - start) / n)
    return best


def main():
    data_dir = Path(sys.argv[1] if len(sys.argv) > 1 else "tension/peer/data")
    meta, splines = load(data_dir)
    print("| case | solver | rtol | max error | end error | steps | RHS evals | Jacobian evals | time (ms) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for case in meta["cases"]:
        t_out, tau_ref = reference(data_dir, case["reference"])
        name = f"70 wt%, D = {case['diameter_um']:g} µm"
        scale = np.max(np.abs(tau_ref))
        for rtol in TOLERANCES + [1e-13]:
            for method in METHODS if rtol != 1e-13 else ["Radau"]:
                tau, steps, nfev, njev = solve(meta, splines, case, method, rtol, t_out)
                err_max = np.max(np.abs(tau - tau_ref)) / scale
                err_end = abs(tau[-1] - tau_ref[-1]) / abs(tau_ref[-1])
                secs = best_time(lambda: solve(meta, splines, case, method, rtol, t_out))
                label = f"scipy {method}" + (" (table floor)" if rtol == 1e-13 else "")
                print(f"| {name} | {label} | {rtol:.0e} | {err_max:.2e} | {err_end:.2e} | {steps} "
                      f"| {nfev} | {njev} | {secs * 1e3:.1f} |")


if __name__ == "__main__":
    main()
