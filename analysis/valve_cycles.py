"""The valve cycle by cycle: does it close, pump and recoil in every cycle, or only the first?

    /usr/bin/python3 -m analysis.valve_cycles RUN [RUN ...] [--csv FILE] [--markdown]

For each complete contraction cycle k of a valve run (period T from its run record), from
its valve_thermo.txt, dumps and field speeds (analysis.field_speed):

* backflow: the volume that flows backward through the flow section over the volume that
  flows either way, int max(-Q, 0) dt / int |Q| dt;
* net flow of each half (mm^2 per metre of depth... in 2D, m^2 -> mm^2);
* each valve's smallest gap between its tips' surfaces (centres less dx) in the half in
  which it must close (valve 1 in the first, section 1 contracting; valve 2 in the second),
  in mm and in dx;
* its closing delay: from the flow's reversal at the valve (the first row of its closing
  half with the flow through its tips' section, Q1 or Q2, backward) to its tips' surfaces
  within 0.5 dx (centres within 1.5 dx), or "never" in that half;
* each flexible section's mean inward displacement (|y0| - |y| over its moving particles,
  from the first frame) at the end of each half: does the swollen section recoil?
* the largest particle speed (thermo) and the largest field speed (cells of one size at
  every preset) of the cycle.

Writes the rows as CSV (default RUN/valve_cycles.csv) and prints them as a markdown table.
"""
import argparse
import os
import sys

import numpy as np

from analysis.cli import write_rows
from analysis.dumps import iter_frames
from analysis.field_speed import CELL_DEFAULT, run_series as field_series
from analysis.run_record import read_run_record, run_scene
from analysis.valve_plots import read_series

# tips' surfaces within this many dx (centres within 1 + CLOSED dx): the valve is shut
CLOSED = 0.5
MM2 = 1e6


def closing_delay(t, q, gap, dx, lo, hi):
    """Seconds from the first row of [lo, hi) with q < 0 (flow backward through the valve)
    to the first row after it with the tips' surfaces within CLOSED dx; nan if either never
    comes in that half."""
    half = (t >= lo) & (t < hi)
    back = np.flatnonzero(half & (q < 0))
    if back.size == 0:
        return float("nan")
    t_rev = t[back[0]]
    shut = np.flatnonzero(half & (t >= t_rev) & (gap - dx <= CLOSED * dx))
    return float(t[shut[0]] - t_rev) if shut.size else float("nan")


def inward_displacements(out, scene, dt, times):
    """({(section, time): mean |y0| - |y| (m) of its moving particles in the dump frame
    nearest the time}, the largest distance (s) of such a frame from its time); y0 from
    the first frame."""
    flex = scene.types["flexible"]
    frames = []
    for header, a in iter_frames(os.path.join(out, "valve.dump")):
        order = np.argsort(a["id"])
        frames.append((header.step * dt, a["id"][order].astype(int), a["y"][order],
                       a["type"][order].astype(int)))
    ftimes = np.array([f[0] for f in frames])
    nearest = {t: int(np.argmin(np.abs(ftimes - t))) for t in times}
    y0 = frames[0][2]
    found = {}
    for t, k in nearest.items():
        _, ids, y, typ = frames[k]
        for name in ("flex1", "flex2"):
            sel = typ == flex
            sel &= np.any([(ids >= scene.bodies[f"{name}_{side}"]["ids"][0]) &
                           (ids <= scene.bodies[f"{name}_{side}"]["ids"][1])
                           for side in ("up", "lo")], axis=0)
            found[(name, t)] = float(np.mean(np.abs(y0[sel]) - np.abs(y[sel])))
    return found, max(abs(ftimes[k] - t) for t, k in nearest.items())


def cycles(out, cell=CELL_DEFAULT, quiet=True):
    """The rows of one run, one per complete cycle."""
    rec = read_run_record(out)
    scene = run_scene(rec)
    if scene is None or "period" not in rec:
        raise ValueError(f"{out}: no run record naming an existing scene folder")
    s = read_series(out)
    if "Q1" not in s:
        raise ValueError(f"{out}/valve_thermo.txt has no Q1, Q2 columns (a run of an older "
                         f"deck): run it again with inputs/valve.in")
    T, dx, dt = float(rec["period"]), scene.dx, float(rec["dt"])
    t, q = s["time"], s["Q"]
    w = np.gradient(t)
    ncyc = int((t[-1] + 0.02 * T) // T)      # the last row lands a few steps before the end
    fs = field_series(out, cell, quiet)
    ft = np.array([r["time"] for r in fs])
    fv = np.array([r["field_speed"] for r in fs])
    ends = [k * T + f * T for k in range(ncyc) for f in (0.5, 1.0)]
    walls, miss = inward_displacements(out, scene, dt, ends)
    if miss > 0.05 * T:
        print(f"analysis.valve_cycles: {out}: the frames lie up to {miss:.3g} s from the "
              f"halves' ends; dump more frames (-var nframes)", file=sys.stderr)
    rows = []
    for k in range(ncyc):
        a, m, b = k * T, (k + 0.5) * T, (k + 1) * T
        cyc, h1, h2 = (t >= a) & (t < b), (t >= a) & (t < m), (t >= m) & (t < b)
        qa = np.abs(q[cyc] * w[cyc]).sum()
        g1 = s["gap1"][h1].min() - dx
        g2 = s["gap2"][h2].min() - dx
        fc = (ft >= a) & (ft <= b)
        rows.append(dict(
            run=os.path.basename(os.path.normpath(out)), cycle=k + 1,
            backflow=float(np.clip(-q[cyc], 0, None) @ w[cyc] / qa) if qa > 0 else float("nan"),
            net_half1_mm2=float(q[h1] @ w[h1] * MM2), net_half2_mm2=float(q[h2] @ w[h2] * MM2),
            gap1_mm=g1 * 1e3, gap1_dx=g1 / dx, gap2_mm=g2 * 1e3, gap2_dx=g2 / dx,
            close1_s=closing_delay(t, s["Q1"], s["gap1"], dx, a, m),
            close2_s=closing_delay(t, s["Q2"], s["gap2"], dx, m, b),
            flex1_in_half1_mm=walls[("flex1", m)] * 1e3, flex1_in_half2_mm=walls[("flex1", b)] * 1e3,
            flex2_in_half1_mm=walls[("flex2", m)] * 1e3, flex2_in_half2_mm=walls[("flex2", b)] * 1e3,
            vmax=float(s["vmax"][cyc].max()),
            field_speed=float(fv[fc].max()) if fc.any() else float("nan")))
    return rows


def markdown(rows):
    def f(v, spec):
        return "never" if isinstance(v, float) and np.isnan(v) else format(v, spec)
    head = ("| run | cycle | backflow | net flow 1st / 2nd half (mm^2) | valve 1 closest, 1st "
            "half (mm / dx) | valve 2 closest, 2nd half (mm / dx) | closing delay 1 / 2 (s) | "
            "section 1 inward, end of 1st / 2nd half (mm) | section 2 inward (mm) | vmax "
            "particle / field (m/s) |")
    lines = [head, "|" + "---|" * 10]
    for r in rows:
        lines.append(
            f"| {r['run']} | {r['cycle']} | {r['backflow']:.1%} | {r['net_half1_mm2']:.2f} / "
            f"{r['net_half2_mm2']:.2f} | {r['gap1_mm']:.3f} / {r['gap1_dx']:.2f} | "
            f"{r['gap2_mm']:.3f} / {r['gap2_dx']:.2f} | {f(r['close1_s'], '.2f')} / "
            f"{f(r['close2_s'], '.2f')} | {r['flex1_in_half1_mm']:.3f} / "
            f"{r['flex1_in_half2_mm']:.3f} | {r['flex2_in_half1_mm']:.3f} / "
            f"{r['flex2_in_half2_mm']:.3f} | {r['vmax']:.4f} / {r['field_speed']:.4f} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="valve run folders")
    ap.add_argument("--cell", type=float, default=CELL_DEFAULT,
                    help=f"field-speed cell (m) [{CELL_DEFAULT:g}]")
    ap.add_argument("--csv", help="all runs' rows in one CSV [RUN/valve_cycles.csv for one run]")
    a = ap.parse_args(argv)
    rows = []
    try:
        for run in a.runs:
            print(f"[valve_cycles] {run}", file=sys.stderr, flush=True)
            rows += cycles(run, a.cell)
    except (ValueError, OSError) as e:
        sys.exit(f"analysis.valve_cycles: {e}")
    if not rows:
        sys.exit(f"analysis.valve_cycles: no complete cycle in {' '.join(a.runs)}")
    path = a.csv or (os.path.join(a.runs[0], "valve_cycles.csv") if len(a.runs) == 1 else None)
    if path:
        write_rows(path, rows)
    print(markdown(rows))


if __name__ == "__main__":
    main()
