"""Paired fluid particles in a valve run, frame by frame: the pairs closer than a fraction of dx
(merged: the Lucy kernel does not part them again), the closest fluid pair, and where the
paired ones sit (how many with their two nearest solid particles both within the fluid-solid
repulsion's reach: in the pocket between two neighbouring solid particles).

  /usr/bin/python3 -m analysis.fluid_pairs OUT [OUT ...] [--below 0.1] [--every 1] [--csv F]

Reads OUT/valve.dump and OUT/valve_run.txt (the scene: dx, which types are fluid and solid,
fsi_reach). Periodic in x, as the scene. Prints one line per frame and run; the last frame's
numbers are the run's summary (doc/pair_dmp_sph.md, "Paired particles" and "Core").
"""
import argparse
import sys

import numpy as np
from scipy.spatial import cKDTree

from analysis.agglomerates import box_coords
from analysis.checks import run_inputs
from analysis.cli import run_main, write_rows
from analysis.dumps import iter_frames


def frame_pairs(atoms, bounds, dx, fluid_types, solid_types, below, reach):
    """One frame's numbers: pairs of fluid particles closer than below dx, the closest
    fluid pair (in dx), the paired particles in a pocket (both nearest solids within reach
    dx, 2% tolerance) and those with one solid at the reach (against a solid), and the fluid
    particles in a pocket at all."""
    # periodic in x, open in y, as the scene
    pos, box = box_coords(np.column_stack([atoms["x"], atoms["y"]]), bounds[:2, 0],
                          bounds[:2, 1], (True, False))
    fluid = np.isin(atoms["type"], fluid_types)
    solid = np.isin(atoms["type"], solid_types)
    tf = cKDTree(pos[fluid], boxsize=box)
    ts = cKDTree(pos[solid], boxsize=box)
    d, _ = tf.query(pos[fluid], k=2)
    pairs = tf.query_pairs(below * dx, output_type="ndarray")
    ds, _ = ts.query(pos[fluid], k=2)
    at_reach = ds[:, 0] < 1.02 * reach * dx
    in_pocket = np.all(ds < 1.02 * reach * dx, axis=1)
    paired = np.unique(pairs.ravel()) if len(pairs) else np.array([], dtype=int)
    return {"pairs": int(len(pairs)), "closest_dx": float(d[:, 1].min() / dx),
            "paired": int(len(paired)), "paired_at_reach": int(at_reach[paired].sum()),
            "paired_in_pocket": int(in_pocket[paired].sum()),
            "fluid_in_pocket": int(in_pocket.sum()), "fluid": int(fluid.sum())}


def run_pairs(out, below=0.1, every=1):
    """[(step, numbers)] for every `every`-th frame of the run in OUT (and its last)."""
    _, scene = run_inputs(out)
    # where the fluid-solid 12-6 repulsion ends, in dx: its cutoff 2^(1/6) r*
    reach = 2.0 ** (1.0 / 6.0) * scene.value("rstar_fsi") / scene.dx
    rows, last = [], None
    for k, (h, a) in enumerate(iter_frames(f"{out}/valve.dump")):
        last = (k, h, a)
        if k % every == 0:
            rows.append((h.step, frame_pairs(a, h.bounds, scene.dx, scene.fluid_types,
                                             scene.solid_types, below, reach)))
    if last is not None and last[0] % every:
        _, h, a = last
        rows.append((h.step, frame_pairs(a, h.bounds, scene.dx, scene.fluid_types,
                                         scene.solid_types, below, reach)))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", nargs="+", help="valve run folders (valve.dump, valve_run.txt)")
    ap.add_argument("--below", type=float, default=0.1,
                    help="a pair closer than this many dx has merged (default 0.1)")
    ap.add_argument("--every", type=int, default=1, help="every n-th frame (default 1)")
    ap.add_argument("--csv", help="write every row to this CSV file")
    args = ap.parse_args(argv)
    table = []
    for out in args.out:
        for step, n in run_pairs(out, args.below, args.every):
            table.append({"run": out, "step": step, **n})
            print(f"{out} step {step}: {n['pairs']} pairs < {args.below} dx, closest "
                  f"{n['closest_dx']:.3f} dx; of the {n['paired']} paired particles "
                  f"{n['paired_at_reach']} against a solid, {n['paired_in_pocket']} in a pocket; "
                  f"fluid in a pocket {n['fluid_in_pocket']} of {n['fluid']}",
                  flush=True)
    if args.csv and table:
        write_rows(args.csv, table)
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main, "analysis.fluid_pairs"))
