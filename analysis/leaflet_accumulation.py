"""Sticky particles gathered at the valves, frame by frame: in the sinus pockets and along the
leaflets (the scene's near_leaflet polygons), on the leaflets themselves, and how long they
stay there. The paper's question (its section 3.3): does the flow alone gather agglomerates
near the valves, or does it take an attraction to the leaflets (eps_wall)?

  /usr/bin/python3 -m analysis.leaflet_accumulation OUT [OUT ...] [--window last-cycle|all]
        [--csv OUT/valve_leaflets.csv]

Per frame of OUT/valve.dump (the scene from OUT/valve_run.txt):
* near: sticky particles inside a near_leaflet polygon; their agglomerates (the sweep's
  definition, analysis.agglomerates: members closer than 1.83 r*) counted near when the
  agglomerate's centre is inside, with their mean size;
* on: sticky particles within ON_LEAFLET r* of a leaflet particle (the first fluid layer sits
  0.85 dx from a solid, r* = dx), and the agglomerates with a member on a leaflet;
* residence: per sticky particle, the lengths of its uninterrupted stays near (and on) the
  leaflets, in frames times the frame interval; the mean over all stays in the window,
  those cut by the window's ends included (so a lower bound where stays are long).

The summary of a run averages the frames of the window: the last cycle (default; the run's
record gives the period) or all frames.
"""
import argparse
import json
import math
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

from analysis import agglomerates
from analysis.checks import run_inputs
from analysis.cli import UserError, run_main, write_rows
from analysis.dumps import iter_frames
from analysis.run_record import run_period

ON_LEAFLET = 1.25     # r*: a sticky particle this close to a leaflet particle is on it


def frame_measures(atoms, bounds, scene):
    """One frame's counts near and on the leaflets, and each sticky particle's (id, near,
    on) membership."""
    lo, hi = bounds[:, 0], bounds[:, 1]
    periodic = (True, False, True)
    sticky = atoms["type"] == scene.types["sticky"]
    leaf = atoms["type"] == scene.types["leaflet"]
    pos = np.column_stack([atoms["x"][sticky], atoms["y"][sticky]])
    ids = atoms["id"][sticky].astype(np.int64)
    row, labels, sizes = agglomerates.analyse_positions(
        pos, lo[:2], hi[:2], periodic[:2], agglomerates.default_cutoff(scene.rstar),
        polygons=scene.near_leaflet)
    near = agglomerates.inside_regions(pos, scene.near_leaflet, lo[:2], hi[:2], periodic[:2])
    leaf_rel, box = agglomerates.box_coords(np.column_stack([atoms["x"][leaf], atoms["y"][leaf]]),
                                            lo[:2], hi[:2], periodic[:2])
    pos_rel, _ = agglomerates.box_coords(pos, lo[:2], hi[:2], periodic[:2])
    dist, _ = cKDTree(leaf_rel, boxsize=box).query(pos_rel)
    on = dist < ON_LEAFLET * scene.rstar
    ncomp = len(sizes)
    on_agg = np.bincount(labels, on.astype(float), ncomp) > 0 if ncomp else np.zeros(0, bool)
    out = {"n_sticky": int(len(ids)), "n_sticky_near": int(near.sum()),
           "n_near": row["n_near"], "mean_near": row["mean_near"],
           "mean_far": row["mean_far"], "mean_size": row["mean_size"],
           "n_sticky_on": int(on.sum()), "n_on": int(on_agg.sum()),
           "mean_on": float(sizes[on_agg].mean()) if on_agg.any() else math.nan}
    return out, ids, near, on


def stays(member, dt):
    """Lengths (time) of the uninterrupted runs of True down each column of member
    (frames x particles), a stay cut by either end included."""
    m = np.asarray(member, dtype=np.int8)
    pad = np.zeros((1, m.shape[1]), dtype=np.int8)
    edges = np.diff(np.vstack([pad, m, pad]), axis=0)
    starts = np.argwhere(edges == 1)
    ends = np.argwhere(edges == -1)
    # argwhere orders by frame then particle: pair starts and ends per particle
    s = starts[np.lexsort((starts[:, 0], starts[:, 1]))]
    e = ends[np.lexsort((ends[:, 0], ends[:, 1]))]
    return (e[:, 0] - s[:, 0]) * dt


WINDOWS = ("last-cycle", "all")
# a run's summaries of both windows, kept where its dumps are not (analysis.sweep_keep)
SUMMARIES = "valve_leaflets.json"


def frame_series(out):
    """(rows per frame, near and on membership per frame, the run record, scene) of the
    valve run in OUT: one pass over its dump."""
    rec, scene = run_inputs(out)
    dt = float(rec["dt"])
    rows, near_m, on_m, ref_ids = [], [], [], None
    for h, a in iter_frames(f"{out}/valve.dump"):
        m, ids, near, on = frame_measures(a, h.bounds, scene)
        order = np.argsort(ids)
        if ref_ids is None:
            ref_ids = ids[order]
        elif not np.array_equal(ref_ids, ids[order]):
            raise UserError(f"the sticky particles of {out}/valve.dump change between "
                            f"frames (step {h.step}): not the frames of one run")
        rows.append({"time": h.step * dt, **m})
        near_m.append(near[order])
        on_m.append(on[order])
    return rows, np.array(near_m), np.array(on_m), rec, scene


def summarise(out, rows, near_m, on_m, rec, scene, window):
    """The summary of a run's frames over the window: means of the counts, residences."""
    period = run_period(rec, scene)
    t = np.array([r["time"] for r in rows])
    keep = t >= t[-1] - period - 1e-9 * period if window == "last-cycle" else np.ones(len(t), bool)
    frame_dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    summary = {"run": out, "eps": rec.get("eps"), "eps_wall": rec.get("eps_wall"),
               "seed": rec.get("seed"), "frames": int(keep.sum()),
               "t_from": float(t[keep][0]), "t_to": float(t[keep][-1])}
    kept = [r for r, k in zip(rows, keep) if k]
    for k in ("n_sticky_near", "n_near", "mean_near", "mean_far", "n_sticky_on", "n_on",
              "mean_on", "mean_size"):
        vals = np.array([r[k] for r in kept], dtype=float)
        summary[k] = float(np.nanmean(vals)) if np.any(np.isfinite(vals)) else math.nan
    for name, mat in (("near", near_m), ("on", on_m)):
        st = stays(mat[keep], frame_dt)
        summary[f"residence_{name}"] = float(st.mean()) if len(st) else 0.0
    return summary


def run_measures(out, window="last-cycle"):
    """(rows per frame, summary over the window) of the valve run in OUT."""
    rows, near_m, on_m, rec, scene = frame_series(out)
    return rows, summarise(out, rows, near_m, on_m, rec, scene, window)


def run_summaries(out):
    """(rows per frame, {window: summary}) of the valve run in OUT, every window of one pass."""
    rows, near_m, on_m, rec, scene = frame_series(out)
    return rows, {w: summarise(out, rows, near_m, on_m, rec, scene, w) for w in WINDOWS}


def run_summary(out, window="last-cycle"):
    """The run's summary over the window: from its dump, or where that is gone from the
    summaries kept beside its series (analysis.sweep_keep)."""
    if os.path.isfile(os.path.join(out, "valve.dump")):
        return run_measures(out, window)[1]
    kept = os.path.join(out, SUMMARIES)
    if not os.path.isfile(kept):
        raise UserError(f"{out}: neither valve.dump nor {SUMMARIES} (analysis.sweep_keep)")
    with open(kept) as fh:
        return dict(json.load(fh)[window], run=out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", nargs="+", help="valve run folders (valve.dump, valve_run.txt)")
    ap.add_argument("--window", choices=("last-cycle", "all"), default="last-cycle",
                    help="the frames the summary averages (default: the last cycle)")
    ap.add_argument("--csv", help="write the per-frame rows of the (first) run here")
    args = ap.parse_args(argv)
    for k, out in enumerate(args.out):
        rows, s = run_measures(out, args.window)
        print(f"{out}: eps {s['eps']} eps_wall {s['eps_wall']} seed {s['seed']}, "
              f"t = {s['t_from']:.2f}-{s['t_to']:.2f} s ({s['frames']} frames): near "
              f"{s['n_sticky_near']:.1f} sticky in {s['n_near']:.1f} agglomerates of "
              f"{s['mean_near']:.2f} (far {s['mean_far']:.2f}), on the leaflets "
              f"{s['n_sticky_on']:.1f} in {s['n_on']:.1f} of {s['mean_on']:.2f}; residence "
              f"near {s['residence_near']:.3f} s, on {s['residence_on']:.3f} s", flush=True)
        if args.csv and k == 0:
            write_rows(args.csv, rows)
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main, "analysis.leaflet_accumulation"))
