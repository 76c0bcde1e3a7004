#!/usr/bin/env python3
"""Continuum bending energy of the prolate fluid vesicle (Helfrich, zero spontaneous
curvature, fixed area A and volume V): E/(8 pi B) against the reduced volume v.

The axisymmetric meridian from pole to pole is discretised into N straight segments of
equal length h = L/N with tangent angles psi_i (the unknowns, with L); the principal
curvatures at the nodes are dpsi/ds and sin(psi)/r, the area and volume are those of
the cone frusta. E = (B/2) * sum over nodes of (c1 + c2)^2 * 2 pi r h. Minimised with
SLSQP at A = 4 pi and V = v * 4 pi / 3 (closure r_N = 0), from a prolate ellipse, for
several N, and extrapolated to h -> 0 (Richardson, error ~ h^2).

Usage: python3 prolate_continuum.py 0.85 0.92   (needs numpy, scipy and autograd, for the
exact gradients)
"""
import sys

import autograd.numpy as np
import numpy
from autograd import grad, jacobian
from scipy.optimize import minimize


def geometry(p):
    psi, length = p[:-1], p[-1]
    n = psi.size
    h = length / n
    r = np.concatenate(([0.0], np.cumsum(h * np.cos(psi))))
    dz = h * np.sin(psi)
    area = np.sum(np.pi * (r[:-1] + r[1:]) * h)
    volume = np.sum(np.pi * dz * (r[:-1] ** 2 + r[:-1] * r[1:] + r[1:] ** 2) / 3.0)
    return psi, h, r, area, volume


def energy_over_8pi(p):
    psi, h, r, _, _ = geometry(p)
    # Interior nodes 1..n-1: c1 = (psi_i - psi_{i-1}) / h, c2 = sin(mean psi) / r.
    c1 = np.diff(psi) / h
    rn = r[1:-1]
    c2 = np.sin(0.5 * (psi[1:] + psi[:-1])) / rn
    e = 0.5 * np.sum((c1 + c2) ** 2 * 2.0 * np.pi * rn * h)
    # The pole nodes (r = 0) carry no area in the node rule; add their half-segment caps
    # as spherical caps of curvature 2 psi/h (exact to O(h^2)).
    for c in (psi[0] / (0.5 * h), (np.pi - psi[-1]) / (0.5 * h)):
        cap_area = np.pi * (0.5 * h) ** 2
        e += 0.5 * (2.0 * c) ** 2 * cap_area
    return e / (8.0 * np.pi)


def solve(v, n, start=None):
    area0, volume0 = 4.0 * np.pi, v * 4.0 * np.pi / 3.0
    if start is None:
        # Prolate ellipse x = a sin t, z = c cos t with roughly the right v.
        c_over_a = 1.0 + 2.2 * (1.0 - v) ** 0.6
        t = np.linspace(0.0, np.pi, 4 * n + 1)
        xs, zs = np.sin(t), c_over_a * np.cos(t)
        seg = np.hypot(np.diff(xs), np.diff(zs))
        s = np.concatenate(([0.0], np.cumsum(seg)))
        ang = np.unwrap(np.arctan2(-np.diff(zs), np.diff(xs)))
        mids = 0.5 * (s[:-1] + s[1:])
        length = s[-1]
        psi = np.interp((np.arange(n) + 0.5) * length / n, mids, ang)
        # Rescale to area 4 pi.
        p = np.concatenate((psi, [length]))
        a = geometry(p)[3]
        p[-1] *= np.sqrt(area0 / a)
    else:
        psi_old, length = start[:-1], start[-1]
        m = psi_old.size
        psi = np.interp((np.arange(n) + 0.5) / n, (np.arange(m) + 0.5) / m, psi_old)
        p = np.concatenate((psi, [length]))
    def constraints(q):
        _, _, r, a, vol = geometry(q)
        return np.stack([a / area0 - 1.0, vol / volume0 - 1.0, r[-1]])

    cons = [{"type": "eq", "fun": constraints, "jac": jacobian(constraints)}]
    res = minimize(
        energy_over_8pi,
        p,
        jac=grad(energy_over_8pi),
        method="SLSQP",
        constraints=cons,
        options={"maxiter": 2000, "ftol": 1e-15},
    )
    _, _, r, a, vol = geometry(res.x)
    v_bar = 6.0 * np.sqrt(np.pi) * vol / a**1.5
    return res, v_bar


def main():
    for v in [float(a) for a in sys.argv[1:]] or [0.85, 0.92]:
        levels, start = [], None
        for n in (50, 100, 200):
            res, v_bar = solve(v, n, start)
            start = res.x
            levels.append((n, res.fun))
            print(f"v {v} N {n} E/8piB {res.fun:.8f} v_bar {v_bar:.8f} ok {res.success}")
        (_, e1), (_, e2), (_, e3) = levels
        order = numpy.log2(abs(e1 - e2) / abs(e2 - e3))
        rich = e3 + (e3 - e2) / (2.0**order - 1.0)
        print(f"v {v} Richardson E/8piB {rich:.8f} (observed order {order:.2f})")


if __name__ == "__main__":
    main()
