"""Validation metrics of the channel decks against the analytic start-up solutions.

Command line:  /usr/bin/python3 -m analysis.validate poiseuille OUTDIR --res 10 20 40
prints the summary line of each resolution found in OUTDIR.
"""
import argparse
import os
import sys

import numpy as np

from analysis import flows
from analysis.cli import run_main
from analysis.dumps import read_dump, read_frames

TSTARS = (0.05, 0.1, 0.5)


def analytic(flow, y, t, L, nu, drive):
    """The series solution of a channel deck; 'fsi_couette' etc. name their base flow last."""
    flow = flow.split("_")[-1]
    if flow == "poiseuille":
        return flows.poiseuille_startup(y, t, L, nu, drive)
    if flow == "couette":
        return flows.couette_startup(y, t, L, nu, drive)
    raise ValueError(f"unknown flow '{flow}' (poiseuille or couette)")


def relative_l2(u, u_ref):
    """sqrt(sum (u - u_ref)^2 / sum u_ref^2) over particles."""
    return float(np.sqrt(np.sum((u - u_ref) ** 2) / np.sum(u_ref**2)))


def dump_path(out, flow, res, tstar):
    return os.path.join(out, f"{flow}_res{res}_t{tstar:g}.dump")


def channel_errors(flow, out, res, L, nu, drive):
    """Relative L2 error of vx at each nu t / L^2 in TSTARS, {tstar: error}."""
    errors = {}
    for ts in TSTARS:
        d = read_dump(dump_path(out, flow, res, ts))
        t = ts * L**2 / nu
        errors[ts] = relative_l2(d["vx"], analytic(flow, d["y"], t, L, nu, drive))
    return errors


def channel_summary(flow, out, res, L, nu, drive):
    err = channel_errors(flow, out, res, L, nu, drive)
    fields = " ".join(f"err_t{ts:g}={e:.5g}" for ts, e in err.items())
    return f"{flow.upper()} res={res} {fields} max_err={max(err.values()):.5g}"


def tait_pressure(rho, rho0, c0):
    """p = B [(rho/rho0)^7 - 1], B = c0^2 rho0 / 7 (the equation of state of dmp/sph)."""
    return c0**2 * rho0 / 7.0 * ((np.asarray(rho) / rho0) ** 7 - 1.0)


def hydrostatic_error(dump, rho0, c0, g, H, dx, skip_layers=3):
    """Relative L2 error of the SPH pressure against rho0 g (H - y).

    The top skip_layers rows are left out: there the kernel support is cut by
    the free surface, and the pressure there is ~ rho0 g dx, below what the
    comparison can resolve.
    """
    d = read_dump(dump)
    keep = d["y"] < H - skip_layers * dx
    p = tait_pressure(d["d_rho"][keep], rho0, c0)
    p_ref = flows.hydrostatic_pressure(H - d["y"][keep], rho0, g)
    return relative_l2(p, p_ref), float(np.max(np.abs(d["vx"])) + np.max(np.abs(d["vy"])))


def hydrostatic_summary(dump, res, rho0, c0, g, H, dx):
    err, vmax = hydrostatic_error(dump, rho0, c0, g, H, dx)
    return f"HYDROSTATIC res={res} err_p={err:.5g} residual_speed={vmax:.3g}"


def lattice_keys(lattice_dump, dx):
    """atom id -> integer lattice cell (i, j) from the positions a deck wrote before moving atoms."""
    d = read_dump(lattice_dump)
    ij = np.rint(np.column_stack([d["x"], d["y"]]) / dx - 0.5).astype(np.int64)
    return dict(zip(d["id"].astype(np.int64), map(tuple, ij)))


def last_frame_by_site(dump, dx, fields=("x", "y")):
    """The last frame's columns of a dump whose first frame is the deck's lattice, in the
    order of the lattice cells the atoms started on (lattice_keys): runs whose atom IDs
    differ (create_atoms numbers atoms by rank) compare row for row."""
    last = read_frames(dump)[-1].atoms
    site = lattice_keys(dump, dx)
    order = sorted(range(len(last["id"])), key=lambda k: site[int(last["id"][k])])
    return {f: last[f][order] for f in fields}


def trajectory_difference(run_a, run_b, dx, fields=("x", "y", "vx", "vy", "d_rho")):
    """Largest relative difference per field between two runs of one deck.

    run_* = (lattice_dump, final_dump). Atoms are matched by their starting
    lattice cell, since atom IDs differ between MPI decompositions. Each
    field's difference is relative to that field's largest magnitude.
    """
    frames = []
    for lattice, final in (run_a, run_b):
        keys = lattice_keys(lattice, dx)
        d = read_dump(final)
        order = sorted(range(len(d["id"])), key=lambda k: keys[int(d["id"][k])])
        frames.append({f: d[f][order] for f in fields})
    a, b = frames
    if len(a[fields[0]]) != len(b[fields[0]]):
        raise ValueError("the two runs have different numbers of atoms")
    return {f: float(np.max(np.abs(a[f] - b[f])) / max(np.max(np.abs(a[f])), 1e-300))
            for f in fields}


def oscillation_frequency(t, y):
    """Angular frequency of a decaying or free oscillation from its zero crossings
    (about the mean), with linear interpolation between samples."""
    t = np.asarray(t, dtype=float)
    s = np.asarray(y, dtype=float) - np.mean(y)
    k = np.nonzero(np.signbit(s[:-1]) != np.signbit(s[1:]))[0]
    if len(k) < 3:
        raise ValueError("fewer than 3 zero crossings: record a longer trace")
    tc = t[k] - s[k] * (t[k + 1] - t[k]) / (s[k + 1] - s[k])
    half_period = np.mean(np.diff(tc))
    return np.pi / half_period


def cantilever_summary(trace, defl, defl_ref, omega_ref):
    data = np.loadtxt(trace, ndmin=2)
    omega = oscillation_frequency(data[:, 0], data[:, 1])
    return (f"LSM_CANTILEVER deflection={defl:.5g} deflection_ref={defl_ref:.5g} "
            f"err_deflection={abs(defl - defl_ref) / defl_ref:.4g} omega={omega:.5g} "
            f"omega_ref={omega_ref:.5g} err_omega={abs(omega - omega_ref) / omega_ref:.4g}")


def fluid_inside_body(frame, body_type=2, fluid_type=1):
    """Fluid particles inside the polygon of a square lattice body's outer particles.

    The body is unwrapped around its first particle (periodic box); its boundary
    is the convex hull of its particles (a square body stays convex). Fluid
    positions are taken as the periodic image nearest to the body's centre.
    """
    from matplotlib.path import Path
    from scipy.spatial import ConvexHull

    _, bounds, d = frame
    length = bounds[:2, 1] - bounds[:2, 0]
    xy = np.column_stack([d["x"], d["y"]])
    body = xy[d["type"] == body_type]
    body = body[0] + (body - body[0]) - length * np.rint((body - body[0]) / length)
    centre = body.mean(axis=0)
    fluid = xy[d["type"] == fluid_type]
    fluid = centre + (fluid - centre) - length * np.rint((fluid - centre) / length)
    hull = Path(body[ConvexHull(body).vertices])
    return int(np.count_nonzero(hull.contains_points(fluid)))


def crossings_summary(dump, nb):
    frames = read_frames(dump)
    counts = [fluid_inside_body(f) for f in frames]
    return f"crossed_max={max(counts)} frames={len(frames)} body_side={nb}"


def channel_arguments(description):
    """The command line shared by the channel-deck tools: flow, dump folder, resolutions, case.

    Returns (parser, finish), where finish(args) fills in the flow's default drive."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("flow", choices=["poiseuille", "couette", "fsi_couette"])
    ap.add_argument("out", help="folder holding the deck's dumps")
    ap.add_argument("--res", type=int, nargs="+", required=True)
    ap.add_argument("--L", type=float, default=1e-3)
    ap.add_argument("--nu", type=float, default=1e-6)
    ap.add_argument("--drive", type=float, default=None,
                    help="F per mass (Poiseuille, default 1e-4) or V0 (Couette, default 2.5e-5)")

    def finish(a):
        if a.drive is None:
            a.drive = 1e-4 if a.flow.endswith("poiseuille") else 2.5e-5
        return a
    return ap, finish


def main(argv=None):
    ap, finish = channel_arguments(__doc__.splitlines()[0])
    a = finish(ap.parse_args(argv))
    for r in a.res:
        print(channel_summary(a.flow, a.out, r, a.L, a.nu, a.drive))


if __name__ == "__main__":
    sys.exit(run_main(main, "analysis.validate"))
