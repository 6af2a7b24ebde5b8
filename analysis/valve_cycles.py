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

The per-frame quantities are kept in RUN/valve_frames.csv, so a run's series folder without
its dumps (valve_thermo.txt, valve_run.txt, valve_frames.csv: bench/results) gives the same
table. Writes the rows as CSV (default RUN/valve_cycles.csv) and prints them as a markdown
table.
"""
import argparse
import os
import sys

import numpy as np

from analysis.cli import write_rows
from analysis.dumps import iter_frames
from analysis.field_speed import CELL_DEFAULT, check_cell, frame_speeds
from analysis.run_record import read_run_record, run_scene
from analysis.valve_plots import read_series
from geometry.scene import ensure as ensure_scene

# tips' surfaces within this many dx (centres within 1 + CLOSED dx): the valve is shut
CLOSED = 0.5
MM2 = 1e6
SECTIONS = ("flex1", "flex2")
# the per-frame series (field speed, sections' displacement) kept beside the run's series
FRAMES = "valve_frames.csv"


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


def section_masks(scene, ids, typ):
    """{section: mask of its moving particles} for atoms of the given IDs and types."""
    flex = typ == scene.types["flexible"]
    out = {}
    for name in SECTIONS:
        ranges = [scene.bodies[f"{name}_{side}"]["ids"] for side in ("up", "lo")]
        out[name] = flex & np.any([(ids >= lo) & (ids <= hi) for lo, hi in ranges], axis=0)
    return out


def frame_rows(out, scene, dt, cell=CELL_DEFAULT, quiet=True):
    """Per dump frame: time, the field and particle speeds in the valves
    (analysis.field_speed) and each section's mean inward displacement |y0| - |y| from the
    first frame (m)."""
    check_cell(cell, scene.dx)
    rows, y0 = [], None
    for header, a in iter_frames(os.path.join(out, "valve.dump")):
        order = np.argsort(a["id"])
        a = {k: v[order] for k, v in a.items()}
        ids, typ = a["id"].astype(int), a["type"].astype(int)
        if y0 is None:
            y0, masks = a["y"].copy(), section_masks(scene, ids, typ)
        row = {"time": header.step * dt, **frame_speeds(a, scene, cell)}
        for name, m in masks.items():
            row[f"{name}_inward"] = float(np.mean(np.abs(y0[m]) - np.abs(a["y"][m])))
        rows.append(row)
        if not quiet:
            print(f"[valve_cycles] {out}: t = {row['time']:.3f} s", file=sys.stderr, flush=True)
    return rows


def read_frames_csv(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {k: np.atleast_1d(data[k]) for k in data.dtype.names}


def frames(out, scene, dt, cell=CELL_DEFAULT, quiet=True):
    """The per-frame series as {column: array}: from the run's dumps (and saved to
    OUT/valve_frames.csv beside them), or from that file where the dumps are gone (a
    committed series: bench/results)."""
    saved = os.path.join(out, FRAMES)
    if not os.path.isfile(os.path.join(out, "valve.dump")):
        if not os.path.isfile(saved):
            raise ValueError(f"{out}: neither valve.dump nor {FRAMES}")
        return read_frames_csv(saved)
    write_rows(saved, frame_rows(out, scene, dt, cell, quiet))
    return read_frames_csv(saved)


def run_scene_or_default(rec, out):
    """The run's scene folder, or the default one of its preset and seed (regenerated where
    missing: a committed series whose run folder is gone)."""
    scene = run_scene(rec)
    if scene is None:
        if "preset" not in rec:
            raise ValueError(f"{out}: no run record (valve_run.txt)")
        scene = ensure_scene(rec["preset"], seed=int(rec.get("seed", 1)), quiet=True)
    return scene


def cycles(out, cell=CELL_DEFAULT, quiet=True):
    """The rows of one run, one per complete cycle."""
    rec = read_run_record(out)
    scene = run_scene_or_default(rec, out)
    s = read_series(out)
    if "Q1" not in s:
        raise ValueError(f"{out}/valve_thermo.txt has no Q1, Q2 columns (a run of an older "
                         f"deck): run it again with inputs/valve.in (-var overwrite yes "
                         f"to replace that run in {out})")
    T, dx, dt = float(rec["period"]), scene.dx, float(rec["dt"])
    t, q = s["time"], s["Q"]
    w = np.gradient(t)
    ncyc = int((t[-1] + 0.02 * T) // T)      # the last row lands a few steps before the end
    fr = frames(out, scene, dt, cell, quiet)
    ft = fr["time"]

    def inward(name, when):
        k = int(np.argmin(np.abs(ft - when)))
        if abs(ft[k] - when) > 0.05 * T:
            print(f"analysis.valve_cycles: {out}: the frame nearest t = {when:g} s is at "
                  f"{ft[k]:g} s; dump more frames (-var nframes)", file=sys.stderr)
        return fr[f"{name}_inward"][k] * 1e3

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
            flex1_in_half1_mm=inward("flex1", m), flex1_in_half2_mm=inward("flex1", b),
            flex2_in_half1_mm=inward("flex2", m), flex2_in_half2_mm=inward("flex2", b),
            vmax=float(s["vmax"][cyc].max()),
            field_speed=float(fr["field_speed"][fc].max()) if fc.any() else float("nan")))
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
