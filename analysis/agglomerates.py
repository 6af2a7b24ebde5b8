"""Agglomerates of sticky particles in a LAMMPS dump: counts, sizes, near the leaflets.

  /usr/bin/python3 -m analysis.agglomerates DUMP [--scene build/valve/tiny-s1] [--cutoff C]
                                                 [--sticky-type 2] [--out DIR]

**Definition.** An agglomerate is a connected component of the graph whose nodes are the
sticky particles (type ``--sticky-type``: the scene's, else 2 as in every deck here) and
whose edges join the pairs closer than the cutoff, distances taken with periodic images
(minimum image). A
sticky particle with no partner is an agglomerate of size 1, so the mean size is
N_sticky / N_agglomerates and starts at 1 as in the paper's Figure 4. This is the
partition LAMMPS's ``compute cluster/atom`` makes (``examples/agglomeration_box``); the
tests compare the two on the same frames.

**Cutoff.** The default is sqrt(10/3) r* = 1.826 r*, the inflection point of the 4-2
potential of ``pair_style dmp/lj42`` (doc/pair_dmp_lj42.md), U(r) = 4 eps [s^4 - s^2] with
s = r*/r. Its force F(r) = -U'(r) = 8 eps (2 r*^4 / r^5 - r*^2 / r^3) is zero at the
minimum r = sqrt(2) r* and most attractive where dF/dr = 8 eps (3 r*^2 / r^4 -
10 r*^4 / r^6) = 0, i.e. r^2 = (10/3) r*^2, where F = -0.526 eps / r*.
Between the minimum and the inflection point the attraction U'(r) = -F(r) grows as the pair
separates, so a pair displaced there is pulled back ever harder: it is held. Beyond the
inflection point the attraction weakens with distance and a pair can be torn apart. The
minimum sqrt(2) r* = 1.41 r* lies inside the cutoff, the potential's own cutoff 3 r*
outside it. "Closer than" is strict (d < cutoff), as in ``compute cluster/atom``.
r* is 1e-4 m unless ``--rstar`` or the scene of ``--scene`` (a folder of ``geometry.valve``
or its valve.json, read by ``geometry.scene.load``) says otherwise; ``--cutoff`` (metres)
overrides all of that. A dump given with ``--scene`` must be one of that scene's runs (its
atom count, the type of each atom ID and the box length are checked, analysis.checks);
``--no-scene-check`` takes the scene's values for a hand-made dump.

**Periodicity** comes from the dump's ``ITEM: BOX BOUNDS`` flags (``pp`` periodic, anything
else not): x in the valve (``pp ff pp``), x and y in the agglomeration box (``pp pp pp``);
``--periodic x`` etc. overrides it. The analysis is 2D (x, y) unless ``--dim 3``.

**Method.** Neighbour pairs from ``scipy.spatial.cKDTree.query_pairs`` with ``boxsize`` the
box length along periodic dimensions and 0 (open) along the others; components from
``scipy.sparse.csgraph.connected_components``; sizes, centres and region tallies with
``numpy.bincount``. No Python loop runs over particles.

**Reading.** Frames are read with MDAnalysis (``format="LAMMPSDUMP"``; topology from the
dump itself) when the dump allows it: columns ``id type`` and ``x y z`` (or ``xu yu zu``),
the same number of atoms in every frame, no ``ITEM: TIME`` / ``ITEM: UNITS`` headers
(``dump_modify time yes`` / ``units yes``). MDAnalysis 2.4 stores float32 and shifts
positions by -(xlo, ylo, zlo); the box bounds are read from the dump's headers here and
added back, so positions are LAMMPS's again (to float32 precision, ~1e-7 relative) before
any region test. Other dumps (e.g. ``id type x y c_clus`` of the agglomeration box, which
has no z column) go through a small numpy reader (``--reader numpy`` forces it).

**Near the leaflets** (with ``--scene``): the scene's ``near_leaflet`` polygons (one per
valve, absolute coordinates; the sinus pockets and a band along the leaflets). An
agglomerate is *near* when its **centre** lies inside a polygon (default,
``--region-rule centre``; the centre is the periodic (circular) mean of its members'
positions along periodic dimensions, the plain mean along the others), or with
``--region-rule any`` when **any member** does. Periodic images of the polygons along x
are tested too. The rest are *far*. mean_near / mean_far count singles like the overall
mean.

**Outputs** in ``--out`` (default: the dump's folder), STEM being the dump's file name
without its extension:

* ``STEM_agglomerates.csv``: per frame ``frame, timestep, time, n_sticky,
  n_agglomerates, mean_size, largest, n_singles, n_near, mean_near, largest_near, n_far,
  mean_far, largest_far`` (region columns ``nan`` without ``--scene``; ``time`` from an
  ``ITEM: TIME`` header, else timestep x ``--dt``, else ``nan``);
* ``STEM_sizes.csv``: the size distribution of the last frame (``size, count``);
* ``STEM_sizes_all.csv``: the distribution of every frame (``frame, timestep, size,
  count``, nonzero counts only);
* ``STEM_mean_size.png``: mean size (all, near, far) and the largest against time.

The last line printed is
``AGGLOMERATES frames=... sticky=... clusters=... mean_size=... largest=...``
(the last frame; ``mean_near=... mean_far=...`` added with ``--scene``).
"""
import argparse
import csv
import math
import os
import sys
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from analysis import checks, dumps
from analysis.cli import run_main
from analysis.dumps import Header
from geometry.scene import load as load_scene

CUTOFF_FACTOR = math.sqrt(10.0 / 3.0)   # inflection point of the 4-2 potential, in r*
RSTAR_DEFAULT = 1e-4
STICKY_DEFAULT = 2                      # the sticky type of every deck here (a scene says its own)
COLUMNS = ("frame", "timestep", "time", "n_sticky", "n_agglomerates", "mean_size", "largest",
           "n_singles", "n_near", "mean_near", "largest_near", "n_far", "mean_far",
           "largest_far")
_MDA_COORDS = (("x", "y", "z"), ("xu", "yu", "zu"))


def _log(msg, quiet=False):
    if not quiet:
        print(f"[analysis.agglomerates] {msg}", file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------------------

def scene_options(scene, regions=True):
    """analyse()'s cutoff, sticky type and (regions) near-leaflet polygons for a valve
    scene (geometry.scene.load())."""
    return dict(cutoff=default_cutoff(scene.rstar), sticky_type=scene.types["sticky"],
                polygons=scene.near_leaflet if regions else None)


def default_cutoff(rstar=RSTAR_DEFAULT):
    return CUTOFF_FACTOR * rstar


# ---------------------------------------------------------------------------------------
# Dump headers and frames
# ---------------------------------------------------------------------------------------

def mdanalysis_can_read(headers):
    """Whether MDAnalysis 2.4's DumpReader reads these frames correctly (see the docstring)."""
    h0 = headers[0]
    cols = set(h0.columns)
    return ({"id", "type"} <= cols
            and any(set(c) <= cols for c in _MDA_COORDS)
            and all(h.natoms == h0.natoms and h.columns == h0.columns for h in headers)
            and not any(h.time is not None or h.units is not None or h.triclinic
                        for h in headers))


@dataclass
class StickyFrame:
    """One frame's sticky atoms."""
    index: int
    header: Header
    ids: np.ndarray                 # sorted atom IDs of the selected (sticky) atoms
    pos: np.ndarray                 # (n, dim) float64, absolute (LAMMPS) coordinates
    reader: str = ""
    extra: dict = field(default_factory=dict)   # other columns (numpy reader only)


def _frames_mdanalysis(path, headers, sticky_type, dim):
    with warnings.catch_warnings():
        # MDAnalysis 2.4 on Python 3.11 warns about xdrlib on import, and the dump
        # topology parser about "Guessed all Masses to 1.0"
        # (its import adds its own DeprecationWarning filter, so silence the display)
        warnings.simplefilter("ignore")
        warnings.showwarning = lambda *args, **kwargs: None
        import MDAnalysis as mda
        u = mda.Universe(path, format="LAMMPSDUMP")
    if len(u.trajectory) != len(headers):
        raise ValueError(f"MDAnalysis sees {len(u.trajectory)} frames, the headers "
                         f"{len(headers)}")
    sel = np.asarray(u.atoms.types).astype(str) == str(sticky_type)
    ids = np.asarray(u.atoms.ids)[sel]
    for k, ts in enumerate(u.trajectory):
        h = headers[k]
        if ts.data.get("step") != h.step:
            raise ValueError(f"frame {k}: MDAnalysis step {ts.data.get('step')}, header {h.step}")
        # MDAnalysis 2.4 subtracts (xlo, ylo, zlo): add it back
        pos = ts.positions[sel, :dim].astype(np.float64) + h.lo[:dim]
        yield StickyFrame(k, h, ids, pos, "mdanalysis")


def _coords(cols, h, dim):
    names = "xyz"[:dim]
    for suffix in ("", "u"):
        if all(n + suffix in cols for n in names):
            return np.column_stack([cols[n + suffix] for n in names])
    for suffix in ("s", "su"):
        if all(n + suffix in cols for n in names):
            frac = np.column_stack([cols[n + suffix] for n in names])
            return h.lo[:dim] + frac * (h.hi - h.lo)[:dim]
    raise ValueError(f"no {dim}D coordinate columns among {list(cols)}")


def _frames_numpy(path, sticky_type, dim):
    for k, (h, atoms) in enumerate(dumps.iter_frames(path)):
        if h.triclinic:
            raise ValueError("triclinic boxes are not supported")
        if "type" not in atoms or "id" not in atoms:
            raise ValueError("the dump needs 'id' and 'type' columns")
        order = np.argsort(atoms["id"], kind="stable")
        sel = order[atoms["type"][order].astype(int) == int(sticky_type)]
        cols = {c: v[sel] for c, v in atoms.items()}
        yield StickyFrame(k, h, cols["id"].astype(np.int64), _coords(cols, h, dim), "numpy",
                          cols)


def sticky_frames(path, sticky_type=STICKY_DEFAULT, dim=2, reader="auto", headers=None):
    """Frames of a dump restricted to the sticky atoms, positions in LAMMPS coordinates.
    reader: 'auto' (MDAnalysis where it can read the dump, else numpy), 'mdanalysis',
    'numpy'."""
    headers = headers if headers is not None else dumps.scan_headers(path)
    if reader == "auto":
        reader = "mdanalysis" if mdanalysis_can_read(headers) else "numpy"
    if reader == "mdanalysis":
        if mdanalysis_can_read(headers):
            return _frames_mdanalysis(path, headers, sticky_type, dim)
        raise ValueError("MDAnalysis cannot read this dump (needs 'id type x y z', a fixed "
                         "atom count, no TIME/UNITS headers); use --reader numpy")
    if reader == "numpy":
        return _frames_numpy(path, sticky_type, dim)
    raise ValueError(f"unknown reader '{reader}'")


# ---------------------------------------------------------------------------------------
# Agglomerates
# ---------------------------------------------------------------------------------------

def box_coords(pos, lo, hi, periodic):
    """Positions relative to lo, wrapped into [0, L) along periodic dimensions, and the
    cKDTree boxsize (L periodic, 0 open)."""
    dim = pos.shape[1]
    lo, hi, per = np.asarray(lo)[:dim], np.asarray(hi)[:dim], np.asarray(periodic[:dim], bool)
    length = hi - lo
    rel = pos - lo
    rel[:, per] = np.mod(rel[:, per], length[per])
    rel[:, per] = np.where(rel[:, per] >= length[per], 0.0, rel[:, per])   # rounding of mod
    return rel, np.where(per, length, 0.0)


def label_agglomerates(pos, lo, hi, periodic, cutoff):
    """Component label of each particle (pairs closer than cutoff, minimum image).
    Returns (n_components, labels)."""
    pos = np.asarray(pos, dtype=float)
    n = len(pos)
    if n == 0:
        return 0, np.zeros(0, dtype=np.int64)
    rel, boxsize = box_coords(pos, lo, hi, periodic)
    per = boxsize > 0
    if np.any(cutoff >= 0.5 * boxsize[per]):
        raise ValueError(f"cutoff {cutoff:g} is not below half the periodic box {boxsize[per]}")
    tree = cKDTree(rel, boxsize=boxsize)
    # strictly closer than the cutoff, like compute cluster/atom (query_pairs uses <=)
    pairs = tree.query_pairs(np.nextafter(cutoff, 0.0), output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])),
                       shape=(n, n))
    ncomp, labels = connected_components(graph, directed=False)
    return int(ncomp), labels


def size_distribution(sizes):
    """counts[s] = number of agglomerates of size s (counts[0] = 0)."""
    return np.bincount(np.asarray(sizes, dtype=np.int64), minlength=2)


def centres(pos, labels, sizes, lo, hi, periodic):
    """Centre of each agglomerate: circular mean along periodic dimensions (so a cluster
    across the boundary has its centre on it, not mid-box), arithmetic mean otherwise."""
    rel, boxsize = box_coords(np.asarray(pos, dtype=float), lo, hi, periodic)
    nc = len(sizes)
    out = np.empty((nc, rel.shape[1]))
    for d in range(rel.shape[1]):   # over dimensions (2 or 3), not particles
        if boxsize[d] > 0:
            ang = 2.0 * np.pi * rel[:, d] / boxsize[d]
            c = np.bincount(labels, np.cos(ang), nc)
            s = np.bincount(labels, np.sin(ang), nc)
            out[:, d] = np.mod(np.arctan2(s, c), 2.0 * np.pi) / (2.0 * np.pi) * boxsize[d]
        else:
            out[:, d] = np.bincount(labels, rel[:, d], nc) / sizes
    return out + np.asarray(lo)[:rel.shape[1]]


def inside_regions(xy, polygons, lo, hi, periodic):
    """Whether each point (x, y; absolute coordinates) lies in any polygon, the polygons'
    periodic images along x (and y) included."""
    from matplotlib.path import Path
    xy = np.asarray(xy, dtype=float)[:, :2]
    inside = np.zeros(len(xy), dtype=bool)
    shifts = [np.array([i * (hi[0] - lo[0]) if periodic[0] else 0.0,
                        j * (hi[1] - lo[1]) if periodic[1] else 0.0])
              for i in ((-1, 0, 1) if periodic[0] else (0,))
              for j in ((-1, 0, 1) if periodic[1] else (0,))]
    for poly in polygons.values():
        poly = np.asarray(poly, dtype=float)
        path, pmin, pmax = Path(poly), poly.min(axis=0), poly.max(axis=0)
        for sh in shifts:
            q = xy - sh
            cand = np.flatnonzero(np.all((q >= pmin) & (q <= pmax), axis=1))  # bounding box
            if len(cand):
                inside[cand] |= path.contains_points(q[cand])
    return inside


def _stats(sizes):
    if len(sizes) == 0:
        return 0, math.nan, 0
    return int(len(sizes)), float(np.mean(sizes)), int(np.max(sizes))


def analyse_positions(pos, lo, hi, periodic, cutoff, polygons=None, region_rule="centre"):
    """Agglomerate figures of one frame. Returns (row dict, labels, sizes)."""
    ncomp, labels = label_agglomerates(pos, lo, hi, periodic, cutoff)
    sizes = np.bincount(labels, minlength=ncomp) if ncomp else np.zeros(0, dtype=np.int64)
    n = len(pos)
    row = {"n_sticky": n, "n_agglomerates": ncomp,
           "mean_size": n / ncomp if ncomp else math.nan,
           "largest": int(sizes.max()) if ncomp else 0,
           "n_singles": int(np.count_nonzero(sizes == 1))}
    for key in ("n_near", "mean_near", "largest_near", "n_far", "mean_far", "largest_far"):
        row[key] = math.nan
    if polygons is not None and ncomp:
        if region_rule == "centre":
            near = inside_regions(centres(pos, labels, sizes, lo, hi, periodic),
                                  polygons, lo, hi, periodic)
        elif region_rule == "any":
            member = inside_regions(pos, polygons, lo, hi, periodic)
            near = np.bincount(labels, member.astype(float), ncomp) > 0
        else:
            raise ValueError(f"unknown region rule '{region_rule}' (centre or any)")
        row["n_near"], row["mean_near"], row["largest_near"] = _stats(sizes[near])
        row["n_far"], row["mean_far"], row["largest_far"] = _stats(sizes[~near])
    return row, labels, sizes


def partition(ids, labels):
    """The agglomerates as a set of frozensets of atom IDs."""
    ids, labels = np.asarray(ids), np.asarray(labels)
    order = np.argsort(labels, kind="stable")
    cuts = np.flatnonzero(np.diff(labels[order])) + 1
    return {frozenset(g.tolist()) for g in np.split(ids[order], cuts)} if len(ids) else set()


def analyse(path, cutoff, sticky_type=STICKY_DEFAULT, dim=2, periodic=None, polygons=None,
            region_rule="centre", reader="auto", dt=None, quiet=True):
    """All frames of a dump. Returns (rows, distributions, last Frame, last labels)."""
    headers = dumps.scan_headers(path)
    nf = len(headers)
    rows, dists = [], []
    frame = labels = None
    t0 = time.time()
    for frame in sticky_frames(path, sticky_type, dim, reader, headers):
        h = frame.header
        per = tuple(periodic) if periodic is not None else h.periodic
        row, labels, sizes = analyse_positions(frame.pos, h.lo, h.hi, per, cutoff, polygons,
                                               region_rule)
        tval = h.time if h.time is not None else (h.step * dt if dt else math.nan)
        rows.append(dict(frame=frame.index, timestep=h.step, time=tval, **row))
        dists.append(size_distribution(sizes))
        _log(f"frame {frame.index + 1}/{nf} step {h.step} ({frame.reader}): "
             f"{row['n_agglomerates']} agglomerates of {row['n_sticky']} sticky, mean "
             f"{row['mean_size']:.4g}, largest {row['largest']} [{time.time() - t0:.1f} s]",
             quiet)
    return rows, dists, frame, labels


# ---------------------------------------------------------------------------------------
# Outputs
# ---------------------------------------------------------------------------------------

def _fmt(v):
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.10g}"
    return str(v)


def write_series(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([_fmt(r[c]) for c in COLUMNS])


def write_distribution(counts, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(("size", "count"))
        for s in np.flatnonzero(counts):
            w.writerow((int(s), int(counts[s])))


def write_all_distributions(rows, dists, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(("frame", "timestep", "size", "count"))
        for r, counts in zip(rows, dists):
            for s in np.flatnonzero(counts):
                w.writerow((r["frame"], r["timestep"], int(s), int(counts[s])))


def plot_mean_size(rows, path, title=""):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = np.array([r["time"] for r in rows], dtype=float)
    use_time = np.all(np.isfinite(t))
    x = t if use_time else np.array([r["timestep"] for r in rows], dtype=float)
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax[0].plot(x, [r["mean_size"] for r in rows], "o-", color="k", label="all")
    near = np.array([r["mean_near"] for r in rows], dtype=float)
    if np.any(np.isfinite(near)):
        ax[0].plot(x, near, "s-", label="near the leaflets")
        ax[0].plot(x, [r["mean_far"] for r in rows], "^-", label="elsewhere")
    ax[0].set_ylabel("mean agglomerate size")
    ax[0].legend()
    ax[1].plot(x, [r["largest"] for r in rows], "o-", color="k")
    ax[1].set_ylabel("largest agglomerate")
    ax[1].set_xlabel("time [s]" if use_time else "timestep")
    if title:
        ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------------------

def parse_periodic(text):
    text = text.lower()
    if text in ("none", "-", ""):
        return (False, False, False)
    if set(text) - set("xyz"):
        raise argparse.ArgumentTypeError(f"--periodic takes letters of xyz or 'none': {text!r}")
    return tuple(c in text for c in "xyz")


def parse_args(argv):
    ap = argparse.ArgumentParser(
        prog="python3 -m analysis.agglomerates",
        description="Agglomerates (connected components of sticky particles closer than a "
                    "cutoff, periodic images included) in a LAMMPS text dump: per-frame "
                    "counts and sizes, near the leaflets with --scene.")
    ap.add_argument("dump", help="LAMMPS text dump (id, type and coordinate columns)")
    ap.add_argument("--scene", "--json", dest="scene",
                    help="the valve scene (its folder or valve.json; geometry.scene.load): "
                         "r*, the sticky type and the near-leaflet polygons")
    ap.add_argument("--no-scene-check", action="store_true",
                    help="take r*, the sticky type and the regions from --scene for a dump "
                         "that is not one of its runs (a hand-made dump): without it, a dump "
                         "whose atoms are not the scene's (count, types, box) is refused")
    ap.add_argument("--cutoff", type=float,
                    help="cluster cutoff in metres (default sqrt(10/3) r*)")
    ap.add_argument("--rstar", type=float,
                    help=f"r* of the 4-2 potential (default: the scene's, else {RSTAR_DEFAULT})")
    ap.add_argument("--sticky-type", type=int,
                    help=f"atom type of the sticky particles (default: the scene's, else "
                         f"{STICKY_DEFAULT}, that of every deck here)")
    ap.add_argument("--periodic", type=parse_periodic,
                    help="periodic dimensions, e.g. 'x', 'xy', 'none' (default: the dump's "
                         "BOX BOUNDS flags)")
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2)
    ap.add_argument("--region-rule", choices=("centre", "any"), default="centre",
                    help="an agglomerate is near the leaflets when its centre (default) or "
                         "any member lies in a near_leaflet polygon")
    ap.add_argument("--reader", choices=("auto", "mdanalysis", "numpy"), default="auto")
    ap.add_argument("--dt", type=float, help="time step (s), for the time column when the "
                                             "dump has no ITEM: TIME")
    ap.add_argument("--out", help="output folder (default: the dump's folder)")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    return ap.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    scene = None
    if args.scene:
        json_file = os.path.isfile(args.scene) and args.scene.endswith(".json")
        folder = os.path.dirname(os.path.abspath(args.scene)) if json_file else args.scene
        checks.folder_kind(folder, "scene")
        scene = load_scene(args.scene)
    if scene is not None and not args.no_scene_check:
        checks.dump_fits_scene(args.dump, scene)
    else:
        checks.first_frame(args.dump)
    rstar = args.rstar or (scene.rstar if scene else RSTAR_DEFAULT)
    cutoff = args.cutoff or default_cutoff(rstar)
    polygons = scene.near_leaflet if scene else None
    if args.sticky_type is None:
        args.sticky_type = scene.types["sticky"] if scene else STICKY_DEFAULT
    out = args.out or os.path.dirname(os.path.abspath(args.dump))
    os.makedirs(out, exist_ok=True)
    stem = os.path.splitext(os.path.basename(args.dump))[0]
    _log(f"{args.dump}: cutoff {cutoff:.6g} m (r* {rstar:g} m), sticky type "
         f"{args.sticky_type}", args.quiet)
    rows, dists, _, _ = analyse(args.dump, cutoff, args.sticky_type, args.dim, args.periodic,
                                polygons, args.region_rule, args.reader, args.dt, args.quiet)
    files = [os.path.join(out, f"{stem}_{name}") for name in
             ("agglomerates.csv", "sizes.csv", "sizes_all.csv", "mean_size.png")]
    write_series(rows, files[0])
    write_distribution(dists[-1], files[1])
    write_all_distributions(rows, dists, files[2])
    plot_mean_size(rows, files[3], title=stem)
    _log("wrote " + ", ".join(files), args.quiet)
    last = rows[-1]
    line = (f"AGGLOMERATES frames={len(rows)} timestep={last['timestep']} "
            f"sticky={last['n_sticky']} clusters={last['n_agglomerates']} "
            f"mean_size={last['mean_size']:.4f} largest={last['largest']}")
    if polygons is not None:
        line += f" mean_near={last['mean_near']:.4f} mean_far={last['mean_far']:.4f}"
    print(line)
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main, "analysis.agglomerates"))
