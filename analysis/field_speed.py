"""The largest speed of the fluid's velocity field in the valves, per dumped frame.

    /usr/bin/python3 -m analysis.field_speed RUN [--cell 2e-3] [--csv RUN/valve_field_speed.csv]

Table 1's 0.04 m/s is read from a velocity field (the paper's Figure 3), not from the single
fastest particle, whose speed does not converge with dx (doc/scaling.md). The field here is
the fluid's velocity averaged over square cells of one physical size at every preset (the
cell no smaller than the coarsest compared preset's h: 2 mm, tiny's h), on a grid anchored at
x = 0 and the axis, so that every preset bins the same places; the field speed of a frame is
the largest |mean velocity| over the cells of the valve regions (the lumen between each
valve region's fixed walls, x from its start over its length Lv: the sinus and the
leaflets) that are at least half full of fluid. The single particle's largest speed in the
same region stands beside it.

Writes RUN/valve_field_speed.csv (time, field speed, particle speed, cells counted) and
prints the largest of each over the run.
"""
import argparse
import os
import sys

import numpy as np
from scipy.stats import binned_statistic_2d

from analysis.dumps import iter_frames
from analysis.run_record import read_run_record, run_scene

# tiny's support radius h = 2.5 dx at dx = 8e-4 m: the coarsest preset's h
CELL_DEFAULT = 2.0e-3
# a cell counts when it holds at least this fraction of the fluid particles it would hold
# filled (cell^2 / dx^2): cells cut by a wall or a leaflet average over a few particles only
MIN_FILL = 0.5


def valve_mask(x, y, layout):
    """Particles in the lumen of either valve region: x in [X0_k, X0_k + Lv), |y| inside
    the lumen at the sinus top."""
    xk = np.mod(x, layout["Lx"])
    inside = np.zeros(x.shape, dtype=bool)
    for x0 in layout["X0"]:
        inside |= (xk >= x0) & (xk < x0 + layout["Lv"])
    return inside & (np.abs(y) <= layout["ymax_lumen"])


def cell_edges(lo, hi, cell):
    """Grid lines at multiples of `cell` covering [lo, hi] (anchored at 0)."""
    return np.arange(np.floor(lo / cell), np.ceil(hi / cell) + 1) * cell


def field_speed(x, y, vx, vy, cell, dx, mask=None):
    """(largest |cell mean velocity|, largest particle speed, cells counted) of the particles
    selected by mask, binned on `cell` squares; cells under MIN_FILL full are left out."""
    if mask is not None:
        x, y, vx, vy = x[mask], y[mask], vx[mask], vy[mask]
    if x.size == 0:
        raise ValueError("field_speed: no fluid particle in the region")
    ex, ey = cell_edges(x.min(), x.max(), cell), cell_edges(y.min(), y.max(), cell)
    stats = binned_statistic_2d(x, y, [vx, vy, np.ones_like(vx)], statistic="sum",
                                bins=[ex, ey]).statistic
    count = stats[2]
    full = count >= MIN_FILL * (cell / dx) ** 2
    if not full.any():
        raise ValueError(f"field_speed: no cell of {cell:g} m is {MIN_FILL:g} full of fluid "
                         f"(dx = {dx:g} m): give a larger --cell")
    speed = np.hypot(stats[0][full], stats[1][full]) / count[full]
    return float(speed.max()), float(np.hypot(vx, vy).max()), int(full.sum())


def check_cell(cell, dx):
    """A cell of at least 2 dx, else ValueError naming the option."""
    if cell < 2 * dx:
        raise ValueError(f"--cell {cell:g} m is under 2 dx = {2 * dx:g} m: a cell would "
                         f"hold a handful of particles; give {CELL_DEFAULT:g} (tiny's h)")


def frame_speeds(atoms, scene, cell):
    """{field_speed, particle_speed, cells} of one dump frame's columns: the scene's fluid
    in its valve regions (analysis.valve_cycles takes the same per frame)."""
    sel = np.isin(atoms["type"].astype(int), scene.types_of("fluid")) & \
        valve_mask(atoms["x"], atoms["y"], scene.meta["layout"])
    fs, ps, n = field_speed(atoms["x"], atoms["y"], atoms["vx"], atoms["vy"], cell, scene.dx,
                            sel)
    return {"field_speed": fs, "particle_speed": ps, "cells": n}


def run_series(out, cell=CELL_DEFAULT, quiet=False):
    """Rows (dicts) of the field and particle speeds of every frame of a valve run."""
    rec = read_run_record(out)
    scene = run_scene(rec)
    if scene is None or "dt" not in rec:
        raise ValueError(f"{out}: no run record (valve_run.txt) naming a scene folder that "
                         f"exists: run inputs/valve.in with -var out {out}")
    check_cell(cell, scene.dx)
    dt = float(rec["dt"])
    rows = []
    for header, a in iter_frames(os.path.join(out, "valve.dump")):
        rows.append({"time": header.step * dt, **frame_speeds(a, scene, cell)})
        if not quiet:
            print(f"[field_speed] t = {rows[-1]['time']:.3f} s: field "
                  f"{rows[-1]['field_speed']:.4g} m/s, particle "
                  f"{rows[-1]['particle_speed']:.4g} m/s", file=sys.stderr, flush=True)
    return rows


def write_csv(rows, path):
    with open(path, "w") as fh:
        fh.write("time,field_speed,particle_speed,cells\n")
        for r in rows:
            fh.write(f"{r['time']:.6g},{r['field_speed']:.6e},{r['particle_speed']:.6e},"
                     f"{r['cells']}\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="a valve run's output folder (valve.dump, valve_run.txt)")
    ap.add_argument("--cell", type=float, default=CELL_DEFAULT,
                    help=f"cell size in m, the same at every preset [{CELL_DEFAULT:g}]")
    ap.add_argument("--csv", help="output CSV [RUN/valve_field_speed.csv]")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    try:
        rows = run_series(a.run, a.cell, a.quiet)
    except (ValueError, OSError) as e:
        sys.exit(f"analysis.field_speed: {e}")
    write_csv(rows, a.csv or os.path.join(a.run, "valve_field_speed.csv"))
    print(f"largest field speed {max(r['field_speed'] for r in rows):.4g} m/s, "
          f"largest particle speed {max(r['particle_speed'] for r in rows):.4g} m/s "
          f"({len(rows)} frames, cells of {a.cell:g} m)")


if __name__ == "__main__":
    main()
