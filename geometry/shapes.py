"""The valve's shapes: the inner wall with its sinus bulges, the fixed walls, flexible strips
and leaflets on their own lattices, their springs, and the near-leaflet regions."""
import math

import numpy as np
from scipy.spatial import cKDTree

from geometry.params import N_ANCHOR_COLS, N_FIXED_LAYERS, N_FLEX_LAYERS, N_LEAF_LAYERS

def bump(t):
    """cos^2-type bump: sin^2(pi t) on [0, 1], 0 elsewhere (C1 at both ends)."""
    t = np.asarray(t, dtype=float)
    return np.where((t >= 0) & (t <= 1), np.sin(np.pi * t) ** 2, 0.0)


def inner_wall(x, lay):
    """|y| of the inner wall surface at x (periodic): D/2 plus the two sinus bulges."""
    xm = np.mod(np.asarray(x, dtype=float), lay["Lx"])
    y = np.full_like(xm, lay["D"] / 2)
    for xs in lay["xs"]:
        y += lay["S"] * bump((xm - xs) / lay["Ls"])
    return y


def _inner_wall_slope(x, lay):
    xm = np.mod(np.asarray(x, dtype=float), lay["Lx"])
    s = np.zeros_like(xm)
    for xs in lay["xs"]:
        t = (xm - xs) / lay["Ls"]
        inside = (t >= 0) & (t <= 1)
        s += np.where(inside, lay["S"] * np.pi / lay["Ls"] * np.sin(2 * np.pi * t), 0.0)
    return s


def resample_curve(px, py, spacing):
    """Points at equal arc length (about `spacing`, mid-interval) along a dense polyline."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(px), np.diff(py)))])
    n = max(1, int(round(s[-1] / spacing)))
    sq = (np.arange(n) + 0.5) * (s[-1] / n)
    return np.interp(sq, s, px), np.interp(sq, s, py)


def fixed_wall(k, lay):
    """Upper fixed wall of valve region k: 3 layers offset outward along the normal."""
    dx, X0 = lay["dx"], lay["X0"][k]
    xd = np.linspace(X0, X0 + lay["Lv"], max(4000, 40 * lay["nv"]))
    yd = inner_wall(xd, lay)
    sl = _inner_wall_slope(xd, lay)
    nrm = np.hypot(sl, 1.0)
    nx, ny = -sl / nrm, 1.0 / nrm
    xs, ys = [], []
    for layer in range(N_FIXED_LAYERS):
        x, y = resample_curve(xd + layer * dx * nx, yd + layer * dx * ny, dx)
        xs.append(x)
        ys.append(y)
    return np.concatenate(xs), np.concatenate(ys)


def flex_strip(k, lay):
    """Upper strip of flexible section k+1 on the global grid, its inner layer at y_flex (on the
    fluid lattice, within dx/2 of D/2): (x, y, is_anchor)."""
    dx, nf = lay["dx"], lay["nf"]
    i, j = np.meshgrid(np.arange(nf), np.arange(N_FLEX_LAYERS), indexing="ij")
    i, j = i.ravel(), j.ravel()
    x = lay["XF"][k] + (i + 0.5) * dx
    y = lay["y_flex"] + j * dx
    anchor = (i < N_ANCHOR_COLS) | (i >= nf - N_ANCHOR_COLS)
    return x, y, anchor


def leaflet(k, lay):
    """Upper leaflet of valve k: lumen-side layer from the base (2 dx inside the wall line, at
    the sinus start) to the tip (tip_gap/2 above the axis); the second layer one spacing
    toward the wall. Returns x, y, is_anchor, index of the lumen-side tip particle."""
    a, n = lay["a_leaf"], lay["ncol"]
    u = np.array([lay["cos_t"], -lay["sin_t"]])          # base -> tip
    nrm = np.array([lay["sin_t"], lay["cos_t"]])         # toward the wall
    base = np.array([lay["xs"][k], lay["y_base"]])
    i, j = np.meshgrid(np.arange(n), np.arange(N_LEAF_LAYERS), indexing="ij")
    i, j = i.ravel(), j.ravel()
    pts = base + (i * a)[:, None] * u + (j * a)[:, None] * nrm
    anchor = i < N_ANCHOR_COLS
    tip = int(np.flatnonzero((i == n - 1) & (j == 0))[0])
    return pts[:, 0], pts[:, 1], anchor, tip


def lattice_bonds(x, y, a, btype_axial, btype_diag):
    """Bonds (i, j, type) between square-lattice neighbours at a (axial) and sqrt(2) a."""
    pairs = cKDTree(np.column_stack([x, y])).query_pairs(1.5 * a, output_type="ndarray")
    if len(pairs) == 0:
        return np.zeros((0, 3), dtype=np.int64)
    d = np.hypot(x[pairs[:, 0]] - x[pairs[:, 1]], y[pairs[:, 0]] - y[pairs[:, 1]])
    axial = np.abs(d - a) < 1e-6 * a
    diag = np.abs(d - math.sqrt(2) * a) < 1e-6 * a
    if not np.all(axial | diag):
        raise RuntimeError("internal: a solid is not on a square lattice "
                           f"(neighbour distances {np.unique(np.round(d / a, 6))} a)")
    bt = np.where(axial, btype_axial, btype_diag)
    return np.column_stack([pairs, bt]).astype(np.int64)


def periodic_tree(x, y, lay):
    """cKDTree periodic in x (box Lx), effectively open in y."""
    off = 2 * lay["ybox"]
    return cKDTree(np.column_stack([np.mod(x, lay["Lx"]), y + off]),
                   boxsize=[lay["Lx"], 8 * lay["ybox"]])


def near_leaflet_polygon(k, lay, npts=161):
    """Polygon [[x, y], ...] of valve k: the sinus pockets behind both leaflets and a band of
    near_band (perpendicular to the leaflets) on their lumen side, from near_band upstream of
    the bases to near_band downstream of the tips, bounded by the inner wall (a C shape open
    upstream, symmetric about the axis)."""
    band, st, ct = lay["band"], lay["sin_t"], lay["cos_t"]
    x0, x1 = lay["xs"][k] - band, lay["xtip"][k] + band
    xs = np.linspace(x0, x1, npts)
    yw = inner_wall(xs, lay)
    ylead = lay["y_base"] - (xs - lay["xs"][k]) * st / ct - band / ct
    keep = ylead > 0
    xstar = lay["xs"][k] + (lay["y_base"] - band / ct) * ct / st      # ylead = 0
    top = np.column_stack([xs, yw])
    bottom = np.column_stack([xs[::-1], -yw[::-1]])
    lo_in = np.column_stack([xs[keep], -ylead[keep]])
    up_in = np.column_stack([xs[keep][::-1], ylead[keep][::-1]])
    poly = np.vstack([top, bottom, lo_in, [[xstar, 0.0]], up_in])
    return poly.tolist()


def point_in_polygon(x, y, polygon):
    """Boolean mask: which points (x, y arrays) lie inside polygon (list of [x, y])."""
    from matplotlib.path import Path
    return Path(np.asarray(polygon)).contains_points(np.column_stack([x, y]))
