"""Analytic start-up solutions used to validate dmp/sph (notes: shared/notes/physics.md).

All functions are vectorised over y (and broadcast over t); walls at y = 0 and y = L.
"""
import argparse

import numpy as np


def poiseuille_startup(y, t, L, nu, F, nterms=200):
    """Plane Poiseuille start-up from rest under body force F (per mass), Morris et al. 1997."""
    y = np.asarray(y, dtype=float)
    n = np.arange(nterms)[:, None]
    k = 2 * n + 1
    series = (4 * F * L**2 / (nu * np.pi**3 * k**3)) * np.sin(k * np.pi * y[None, :] / L) \
        * np.exp(-(k**2) * np.pi**2 * nu * t / L**2)
    return F / (2 * nu) * y * (L - y) - series.sum(axis=0)


def couette_startup(y, t, L, nu, V0, nterms=400):
    """Couette start-up: bottom plate at rest, top plate (y = L) moving at V0 from t = 0."""
    y = np.asarray(y, dtype=float)
    n = np.arange(1, nterms + 1)[:, None]
    series = (2 * V0 / (n * np.pi)) * (-1.0) ** n * np.sin(n * np.pi * y[None, :] / L) \
        * np.exp(-(n**2) * np.pi**2 * nu * t / L**2)
    return V0 * y / L + series.sum(axis=0)


def hydrostatic_pressure(depth, rho0, g):
    """Pressure of a fluid at rest under gravity g at a given depth below the free surface."""
    return rho0 * g * np.asarray(depth, dtype=float)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Print an analytic start-up profile as CSV (y,u).")
    ap.add_argument("flow", choices=["poiseuille", "couette"])
    ap.add_argument("--L", type=float, default=1e-3)
    ap.add_argument("--nu", type=float, default=1e-6)
    ap.add_argument("--F", type=float, default=1e-4, help="body force per mass (Poiseuille)")
    ap.add_argument("--V0", type=float, default=2.5e-5, help="plate speed (Couette)")
    ap.add_argument("--tstar", type=float, default=0.1, help="nu t / L^2")
    ap.add_argument("--n", type=int, default=21, help="number of y points")
    a = ap.parse_args(argv)
    y = np.linspace(0, a.L, a.n)
    t = a.tstar * a.L**2 / a.nu
    if a.flow == "poiseuille":
        u = poiseuille_startup(y, t, a.L, a.nu, a.F)
    else:
        u = couette_startup(y, t, a.L, a.nu, a.V0)
    print("y,u")
    for yi, ui in zip(y, u):
        print(f"{yi:.6e},{ui:.6e}")


if __name__ == "__main__":
    main()
