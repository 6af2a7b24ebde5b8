"""Two-valve periodic vein of Baksamawi et al. (2021): particles, bonds, LAMMPS files.

    /usr/bin/python3 -m geometry.valve --preset small --out build/valve/small [--seed 1]
        [--dx DX] [--D 8.7e-3] [--leaflet-length 17.5e-3] ... [--set NAME=VALUE] [--no-data]

writes into OUT: valve.data (read_data file, atom_style bond, with a `dmp_sph_state`
section), valve.params.in (LAMMPS variables), valve.json (counts, parameters, groups,
leaflet IDs, near-leaflet polygons) and valve.png (preview). The scene, its parameters
and their sources are described in geometry/README.md.

Scene, in metres (SI, 2D: masses, forces, energies per metre of depth): x along the vein,
periodic with period Lx; y across, axis at y = 0. Along x:

    [valve region 1: fixed wall + sinus + 2 leaflets][flexible section 1]
    [valve region 2: fixed wall + sinus + 2 leaflets][flexible section 2] -> periodic

Every length is physical (the same for every preset); only dx changes. Solids are built
on their own square lattices so that every spring starts exactly at its rest length.
"""
import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

# ---------------------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------------------

PRESETS = {"paper": 1.0e-4, "small": 4.0e-4, "tiny": 8.0e-4}

# Table 1 of the paper (dx = 1e-4 m): the counts the paper preset is designed to match.
TABLE1 = {"total": 168676, "fluid": 141030, "sticky": 15520, "fixed": 4972,
          "flexible": 5750, "leaflet": 1404, "per_leaflet": 351}

SHAPE_DEFAULTS = {
    "D": 8.7e-3,               # lumen diameter: distance between the inner wall layers
    "valve_length": 41.6e-3,   # x length of each fixed-wall (valve) region
    "flex_length": 48.0e-3,    # x length of each flexible section
    "anchor_offset": 8.0e-3,   # start of a valve region -> leaflet base = sinus start
    "leaflet_length": 17.5e-3,  # leaflet base -> tip, along its lumen-side layer
    "tip_gap": 1.0e-3,         # distance between the lumen-side tips of a valve at rest
    "sinus_length": 24.0e-3,   # x length of the sinus bulge (starts at the leaflet base)
    "sinus_depth": 1.0e-3,     # outward bulge of each wall at the sinus centre
    "near_band": 2.0e-3,       # width of the near-leaflet band for the analysis
    "ymargin": 2.0e-3,         # box margin beyond the outer wall layer, in y
}
SCENE_DEFAULTS = {
    "sticky_fraction": TABLE1["sticky"] / (TABLE1["fluid"] + TABLE1["sticky"]),
    "fluid_clearance": 0.9,    # fluid removed closer than this * dx to any solid particle
}
PHYSICS_DEFAULTS = {
    "rho0": 1056.0,        # kg/m^3 (Table 1)
    "c0": 10.0,            # m/s, virtual sound speed
    "mu": 0.0035,          # Pa s
    "h_over_dx": 2.5,      # SPH support radius h = 2.5 dx (Table 1: 2.5e-4 at dx 1e-4)
    "Krep_ref": 1.0e-4,    # J, 12-6 repulsion constant at dx_ref
    "F_ref": 0.008,        # N, contraction force per particle at dx_ref (Table 1)
    "F_calib": 0.2,        # F_contract = F_calib F_ref dx/dx_ref: our scene reaches the
                           # paper's vmax ~0.04 m/s at F/5 (doc/valve.md, "Calibration of F")
    "dx_ref": 1.0e-4,      # the paper's particle spacing
    "Kb_flex": 1.0e5,      # LAMMPS harmonic K (E = K (r - r0)^2), flexible wall
    "Kb_leaf": 5.0e6,      # LAMMPS harmonic K, leaflets
    "gamma_flex": 1.0,     # kg/s, fix viscous, flexible wall
    "gamma_leaf": 0.1,     # kg/s, fix viscous, leaflets
    "period": 3.0,         # s, one contraction cycle (5 cycles in 15 s)
    "yaxis": 0.0,          # y of the axis
}

N_FIXED_LAYERS, N_FLEX_LAYERS, N_LEAF_LAYERS = 3, 3, 2
N_ANCHOR_COLS = 2          # anchored columns at a leaflet base / at each flexible-section end
BASE_CLEARANCE = 2.0       # leaflet base (lumen side) sits this many dx inside the wall line
MIN_TIP_GAP = 1.0          # tips closer than this many dx: overlapping leaflets
MIN_DIST = 0.5             # no two particles closer than this many dx

# LAMMPS encoding
T_FLUID, T_STICKY, T_FIXED, T_FLEX, T_LEAF, T_ANCHOR = 1, 2, 3, 4, 5, 6
TYPE_NAMES = {1: "fluid", 2: "sticky fluid", 3: "fixed wall", 4: "flexible wall",
              5: "leaflet", 6: "anchored solid"}
B_FLEX, B_FLEX_DIAG, B_LEAF, B_LEAF_DIAG = 1, 2, 3, 4
MOL_FLUID, MOL_FIXED = 0, 1
MOL_FLEX = {1: 2, 2: 3}                                   # section -> mol ID
MOL_LEAF = {(1, "up"): 11, (1, "lo"): 12, (2, "up"): 21, (2, "lo"): 22}


class GeometryError(ValueError):
    """A malformed parameter: names it, its bad value, and how to fix it."""

    def __init__(self, param, value, problem, fix):
        self.param, self.value, self.problem, self.fix = param, value, problem, fix
        super().__init__(f"{param} = {value!r}: {problem}; {fix}")


def default_params(preset="small"):
    """All parameters of a preset (flat dict, SI units)."""
    if preset not in PRESETS:
        raise GeometryError("preset", preset, "unknown preset",
                            f"use one of {', '.join(PRESETS)}")
    p = {"preset": preset, "dx": PRESETS[preset], "seed": 1}
    p.update(SHAPE_DEFAULTS)
    p.update(SCENE_DEFAULTS)
    p.update(PHYSICS_DEFAULTS)
    return p


_CLOCK = {"t0": time.time()}


def progress(msg, quiet=False, restart=False):
    """One progress line, with the seconds since the last restart (the start of a build)."""
    if restart:
        _CLOCK["t0"] = time.time()
    if not quiet:
        print(f"[geometry.valve {time.time() - _CLOCK['t0']:6.2f} s] {msg}", flush=True)


# ---------------------------------------------------------------------------------------
# Layout and checks
# ---------------------------------------------------------------------------------------

def _positive(p, names, allow_zero=False):
    for name in names:
        v = p[name]
        ok = isinstance(v, (int, float)) and math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
        if not ok:
            need = "non-negative" if allow_zero else "positive"
            raise GeometryError(name, v, f"must be a finite {need} number",
                                f"give a {need} value (SI units)")


def layout(p):
    """Checks the parameters and returns the derived layout (dict), or raises GeometryError."""
    _positive(p, ["dx", "D", "valve_length", "flex_length", "leaflet_length", "sinus_length",
                  "near_band", "rho0", "c0", "h_over_dx", "dx_ref", "period", "fluid_clearance"])
    _positive(p, ["anchor_offset", "sinus_depth", "ymargin", "mu", "Krep_ref", "F_ref", "F_calib",
                  "Kb_flex", "Kb_leaf", "gamma_flex", "gamma_leaf"], allow_zero=True)
    dx = float(p["dx"])
    sf = p["sticky_fraction"]
    if not (isinstance(sf, (int, float)) and 0.0 <= sf < 1.0):
        raise GeometryError("sticky_fraction", sf, "must lie in [0, 1)",
                            "give the fraction of fluid particles made sticky, e.g. 0.0991")
    if not (isinstance(p["seed"], int) and p["seed"] >= 0):
        raise GeometryError("seed", p["seed"], "must be a non-negative integer", "e.g. --seed 1")
    if not 0.5 <= p["fluid_clearance"] <= 1.5:
        raise GeometryError("fluid_clearance", p["fluid_clearance"], "must lie in [0.5, 1.5] dx",
                            "use about 0.9")
    if not isinstance(p["yaxis"], (int, float)) or p["yaxis"] != 0.0:
        raise GeometryError("yaxis", p["yaxis"], "the generator builds the axis at y = 0",
                            "keep yaxis = 0")

    nv, nf = int(round(p["valve_length"] / dx)), int(round(p["flex_length"] / dx))
    Lv, Lf = nv * dx, nf * dx
    if nf < 2 * N_ANCHOR_COLS + 2:
        raise GeometryError("flex_length", p["flex_length"],
                            f"a flexible section needs at least {2 * N_ANCHOR_COLS + 2} columns "
                            f"(2 anchored at each end), it has {nf} at dx = {dx:g}",
                            f"make flex_length >= {(2 * N_ANCHOR_COLS + 2) * dx:g} m or dx smaller")
    D, S, Ls, a0 = p["D"], p["sinus_depth"], p["sinus_length"], p["anchor_offset"]
    if a0 < 2 * dx:
        raise GeometryError("anchor_offset", a0, "the leaflet base would touch the flexible "
                            "section before the valve region", f"make anchor_offset >= {2 * dx:g} m")
    if a0 + Ls > Lv - 2 * dx:
        raise GeometryError("sinus_length", Ls, f"sections overlap: the sinus ends at "
                            f"{a0 + Ls:g} m into a valve region of {Lv:g} m (it must end "
                            f"2 dx before the flexible section)",
                            f"make anchor_offset + sinus_length <= valve_length - 2 dx = "
                            f"{Lv - 2 * dx:g} m")
    g = p["tip_gap"]
    if not (isinstance(g, (int, float)) and math.isfinite(g)) or g <= 0:
        raise GeometryError("tip_gap", g, "the leaflet tips cross the axis",
                            "give a positive gap between the two tips of a valve, e.g. 1e-3 m")
    if g < MIN_TIP_GAP * dx:
        raise GeometryError("tip_gap", g, f"the leaflet tips overlap each other (gap < "
                            f"{MIN_TIP_GAP:g} dx = {MIN_TIP_GAP * dx:g} m)",
                            f"make tip_gap >= {MIN_TIP_GAP * dx:g} m or dx smaller")
    y_base = D / 2 - BASE_CLEARANCE * dx
    drop = y_base - g / 2
    if drop <= 0:
        raise GeometryError("D", D, f"no room for the leaflets: the base ({BASE_CLEARANCE:g} dx "
                            f"inside the wall) is not above the tip (tip_gap/2 = {g / 2:g} m)",
                            f"make D > tip_gap + {2 * BASE_CLEARANCE:g} dx = "
                            f"{g + 2 * BASE_CLEARANCE * dx:g} m")
    L = p["leaflet_length"]
    if L <= drop * 1.0001:
        raise GeometryError("leaflet_length", L, f"too short to reach from the wall to the "
                            f"tip gap (it must exceed {drop:g} m)",
                            f"make leaflet_length > {drop:g} m")
    sin_t = drop / L
    cos_t = math.sqrt(1.0 - sin_t ** 2)
    ncol = int(round(L / dx)) + 1
    a_leaf = L / (ncol - 1)
    if ncol < N_ANCHOR_COLS + 2:
        raise GeometryError("leaflet_length", L, f"only {ncol} columns at dx = {dx:g}",
                            f"make leaflet_length >= {(N_ANCHOR_COLS + 1) * dx:g} m")
    tip_dx = a0 + L * cos_t          # tip x, from the start of its valve region
    if tip_dx + a_leaf * sin_t > Lv - 2 * dx:
        raise GeometryError("leaflet_length", L, f"longer than fits the lumen: the tip would "
                            f"be {tip_dx:g} m into a valve region of {Lv:g} m, over the "
                            f"flexible section", f"make leaflet_length <= "
                            f"{math.hypot(Lv - 3 * dx - a0, drop):g} m or valve_length longer")
    band = p["near_band"]
    if g / 2 >= band * (sin_t / cos_t + 1.0 / cos_t):
        raise GeometryError("near_band", band, "the near-leaflet bands of the two leaflets of "
                            "a valve do not meet at the axis (the polygon would split)",
                            f"make near_band > {g / 2 / (sin_t / cos_t + 1 / cos_t):g} m")

    Lx = 2 * (nv + nf) * dx
    X0 = [0.0, (nv + nf) * dx]                      # start of valve region k (k = 0, 1)
    lay = dict(dx=dx, nv=nv, nf=nf, Lv=Lv, Lf=Lf, Lx=Lx, D=D, S=S, Ls=Ls, X0=X0,
               xs=[x + a0 for x in X0],      # sinus start = leaflet base
               XF=[x + Lv for x in X0],      # start of flexible section k+1
               y_base=y_base, sin_t=sin_t, cos_t=cos_t, theta_deg=math.degrees(math.asin(sin_t)),
               ncol=ncol, a_leaf=a_leaf, L=L, gap=g,
               xtip=[x + tip_dx for x in X0], band=band,
               ymax_lumen=D / 2 + S,
               ywall_out=D / 2 + S + (N_FIXED_LAYERS - 1) * dx)
    lay["ybox"] = lay["ywall_out"] + max(p["ymargin"], 2 * dx)
    return lay


# ---------------------------------------------------------------------------------------
# Shapes
# ---------------------------------------------------------------------------------------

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
    """Upper strip of flexible section k+1 on the global grid: (x, y, is_anchor, i, j)."""
    dx, nf = lay["dx"], lay["nf"]
    i, j = np.meshgrid(np.arange(nf), np.arange(N_FLEX_LAYERS), indexing="ij")
    i, j = i.ravel(), j.ravel()
    x = lay["XF"][k] + (i + 0.5) * dx
    y = lay["D"] / 2 + j * dx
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


# ---------------------------------------------------------------------------------------
# The scene
# ---------------------------------------------------------------------------------------

@dataclass
class Scene:
    params: dict
    lay: dict
    x: np.ndarray = None
    y: np.ndarray = None
    type: np.ndarray = None
    mol: np.ndarray = None
    bonds: np.ndarray = None          # (n, 3): atom ID 1, atom ID 2, bond type
    bodies: dict = field(default_factory=dict)   # name -> {mol, ids [lo, hi], n, ...}
    leaflets: dict = field(default_factory=dict)
    near_leaflet: dict = field(default_factory=dict)
    sticky_draw: str = "separated"    # how the sticky particles were drawn (draw_sticky)

    @property
    def natoms(self):
        return len(self.x)

    def counts(self):
        t, m = self.type, self.mol
        flex_m = np.isin(m, list(MOL_FLEX.values()))
        leaf_m = np.isin(m, list(MOL_LEAF.values()))
        c = {"total": int(len(t)),
             "fluid": int(np.sum(t == T_FLUID)), "sticky": int(np.sum(t == T_STICKY)),
             "fixed": int(np.sum(t == T_FIXED)),
             "flexible": int(np.sum(flex_m)), "leaflet": int(np.sum(leaf_m)),
             "anchor": int(np.sum(t == T_ANCHOR)),
             "anchor_flexible": int(np.sum(flex_m & (t == T_ANCHOR))),
             "anchor_leaflet": int(np.sum(leaf_m & (t == T_ANCHOR))),
             "bonds": int(len(self.bonds))}
        c["per_leaflet"] = {str(mm): int(np.sum(m == mm)) for mm in MOL_LEAF.values()}
        c["per_type"] = {str(tt): int(np.sum(t == tt)) for tt in TYPE_NAMES}
        c["per_mol"] = {str(int(mm)): int(n) for mm, n in zip(*np.unique(m, return_counts=True))}
        c["per_bond_type"] = {str(bt): int(np.sum(self.bonds[:, 2] == bt)) for bt in range(1, 5)}
        return c


def _periodic_tree(x, y, lay):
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


def draw_sticky(fx, fy, dx, nx, nst, rng):
    """Indices of the nst sticky particles among the fluid sites (fx, fy), and the draw used.

    The paper starts with every sticky particle on its own (its Figure 4 starts at mean size
    1). A plain random draw at 10% puts about 0.8 sticky particles within the agglomerate
    cutoff (1.83 dx, analysis/agglomerates.py) of each sticky one, so the scene would start
    with mean size ~1.4. The draw is therefore made on one of the four 2 dx sublattices of the
    fluid lattice (offset chosen by the seed): any two sticky particles start at least 2 dx
    apart, and the sites stay uniformly spread. It holds up to ~25% of the fluid; beyond that
    (a user's sticky_fraction) the draw falls back to plain random, recorded in valve.json."""
    i = np.rint(fx / dx - 0.5).astype(np.int64)
    j = np.rint(fy / dx - 0.5).astype(np.int64)
    a, b = rng.integers(0, 2, size=2)
    cand = (i % 2 == a) & (j % 2 == b)
    if nx % 2:   # odd lattice in x: the sites i = 0 and nx - 1 are neighbours across the boundary
        cand &= i != (nx - 1 if a == 0 else -1)
    cand = np.flatnonzero(cand)
    if nst <= len(cand):
        return rng.choice(cand, size=nst, replace=False), "separated"
    return rng.choice(len(fx), size=nst, replace=False), "random"


def build(params, quiet=False):
    """Builds the scene in memory (nothing written). Raises GeometryError on bad parameters."""
    p = dict(params)
    lay = layout(p)
    dx = lay["dx"]
    progress(f"preset {p['preset']}: dx = {dx:g} m, Lx = {lay['Lx']:g} m, D = {lay['D']:g} m, "
             f"leaflets {lay['ncol']} x {N_LEAF_LAYERS} at {lay['theta_deg']:.2f} deg", quiet, restart=True)

    # solids: list of pieces, in atom-ID order
    pieces = []
    for k in range(2):
        xw, yw = fixed_wall(k, lay)
        for side, sgn in (("up", 1), ("lo", -1)):
            pieces.append(dict(name=f"fixed_v{k + 1}_{side}", mol=MOL_FIXED, x=xw, y=sgn * yw,
                               type=np.full(len(xw), T_FIXED), bonds=np.zeros((0, 3), np.int64)))
    for k in range(2):
        xf, yf, anc = flex_strip(k, lay)
        b = lattice_bonds(xf, yf, dx, B_FLEX, B_FLEX_DIAG)
        for side, sgn in (("up", 1), ("lo", -1)):
            pieces.append(dict(name=f"flex{k + 1}_{side}", mol=MOL_FLEX[k + 1], x=xf, y=sgn * yf,
                               type=np.where(anc, T_ANCHOR, T_FLEX), bonds=b))
    for k in range(2):
        xl, yl, anc, tip = leaflet(k, lay)
        b = lattice_bonds(xl, yl, lay["a_leaf"], B_LEAF, B_LEAF_DIAG)
        for side, sgn in (("up", 1), ("lo", -1)):
            pieces.append(dict(name=f"leaf_v{k + 1}_{side}", mol=MOL_LEAF[(k + 1, side)], x=xl,
                               y=sgn * yl, type=np.where(anc, T_ANCHOR, T_LEAF), bonds=b, tip=tip))
    sx = np.concatenate([pc["x"] for pc in pieces])
    sy = np.concatenate([pc["y"] for pc in pieces])
    progress(f"solids: {len(sx)} particles in {len(pieces)} pieces", quiet)

    # fluid: square lattice (i + 1/2, j + 1/2) dx inside the lumen, away from the solids
    nx = int(round(lay["Lx"] / dx))
    jmax = int(math.ceil(lay["ymax_lumen"] / dx)) + 1
    gx, gy = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(-jmax, jmax) + 0.5) * dx,
                         indexing="ij")
    fx, fy = gx.ravel(), gy.ravel()
    inside = np.abs(fy) < inner_wall(fx, lay)
    fx, fy = fx[inside], fy[inside]
    progress(f"fluid lattice: {len(fx)} sites in the lumen; removing those within "
             f"{p['fluid_clearance']:g} dx of a solid", quiet)
    dist, _ = _periodic_tree(sx, sy, lay).query(np.column_stack([fx, fy + 2 * lay["ybox"]]), k=1,
                                                distance_upper_bound=p["fluid_clearance"] * dx)
    far = ~np.isfinite(dist)
    fx, fy = fx[far], fy[far]
    nfl = len(fx)
    rng = np.random.default_rng(p["seed"])
    nst = int(round(p["sticky_fraction"] * nfl))
    ftype = np.full(nfl, T_FLUID)
    pick, sticky_draw = draw_sticky(fx, fy, dx, nx, nst, rng)
    ftype[pick] = T_STICKY
    progress(f"fluid: {nfl} particles, {nst} of them sticky (seed {p['seed']}, {sticky_draw} "
             f"draw)", quiet)

    # assemble: IDs follow the piece order, then the fluid
    sc = Scene(params=p, lay=lay, sticky_draw=sticky_draw)
    xs_, ys_, ts_, ms_, bs_ = [], [], [], [], []
    nxt = 1
    for pc in pieces:
        n = len(pc["x"])
        ids = (nxt, nxt + n - 1)
        sc.bodies[pc["name"]] = {"mol": pc["mol"], "ids": list(ids), "n": n}
        xs_.append(pc["x"])
        ys_.append(pc["y"])
        ts_.append(pc["type"])
        ms_.append(np.full(n, pc["mol"]))
        if len(pc["bonds"]):
            bs_.append(np.column_stack([pc["bonds"][:, :2] + nxt, pc["bonds"][:, 2]]))
        if "tip" in pc:
            anc_ids = (np.flatnonzero(pc["type"] == T_ANCHOR) + nxt).tolist()
            sc.leaflets[pc["name"]] = {"mol": pc["mol"], "ids": list(ids), "n": n,
                                       "tip_id": int(nxt + pc["tip"]), "anchor_ids": anc_ids,
                                       "tip_xy": [float(pc["x"][pc["tip"]]),
                                                  float(pc["y"][pc["tip"]])]}
        nxt += n
    sc.bodies["fluid"] = {"mol": MOL_FLUID, "ids": [nxt, nxt + nfl - 1], "n": nfl}
    sc.x = np.concatenate(xs_ + [fx])
    sc.y = np.concatenate(ys_ + [fy])
    sc.type = np.concatenate(ts_ + [ftype]).astype(np.int64)
    sc.mol = np.concatenate(ms_ + [np.full(nfl, MOL_FLUID)]).astype(np.int64)
    sc.bonds = np.vstack(bs_).astype(np.int64)
    sc.near_leaflet = {f"valve{k + 1}": near_leaflet_polygon(k, lay) for k in range(2)}
    check_scene(sc)
    progress(f"scene: {sc.natoms} particles, {len(sc.bonds)} bonds; spacing checks passed", quiet)
    return sc


def check_scene(sc):
    """No two particles closer than 0.5 dx; solids at least the clearance from the fluid;
    solid bodies apart; bonds at their rest lengths. Raises GeometryError otherwise."""
    lay, dx = sc.lay, sc.lay["dx"]
    tree = _periodic_tree(sc.x, sc.y, lay)
    close = tree.query_pairs(MIN_DIST * dx, output_type="ndarray")
    if len(close):
        i, j = close[0]
        raise GeometryError("dx", dx, f"{len(close)} particle pairs closer than {MIN_DIST:g} dx "
                            f"(e.g. IDs {i + 1} ({TYPE_NAMES[sc.type[i]]}) and {j + 1} "
                            f"({TYPE_NAMES[sc.type[j]]}) at ({sc.x[i]:.6g}, {sc.y[i]:.6g}))",
                            "make dx smaller or the leaflets/sinus less steep")
    solid = sc.type >= T_FIXED
    near = tree.query_pairs(0.999 * sc.params["fluid_clearance"] * dx, output_type="ndarray")
    if len(near):
        si, sj = solid[near[:, 0]], solid[near[:, 1]]
        bad = si != sj
        if np.any(bad):
            raise GeometryError("fluid_clearance", sc.params["fluid_clearance"],
                                f"{int(bad.sum())} fluid particles overlap a solid",
                                "internal error: report it")
        both = near[si & sj]
        other = sc.mol[both[:, 0]] != sc.mol[both[:, 1]]
        if np.any(other):
            i, j = both[other][0]
            raise GeometryError("dx", dx, f"two solid bodies overlap (IDs {i + 1} and {j + 1}, "
                                f"mol {sc.mol[i]} and {sc.mol[j]})",
                                "make dx smaller or move the leaflets away from the walls")
    b = sc.bonds
    d = np.hypot(sc.x[b[:, 0] - 1] - sc.x[b[:, 1] - 1], sc.y[b[:, 0] - 1] - sc.y[b[:, 1] - 1])
    r0 = rest_lengths(lay)
    err = np.abs(d - np.array([r0[t] for t in range(1, 5)])[b[:, 2] - 1])
    if err.size and err.max() > 1e-9 * dx:
        raise RuntimeError(f"internal: bond off its rest length by {err.max():g} m")
    if np.any(sc.mol[b[:, 0] - 1] != sc.mol[b[:, 1] - 1]):
        raise RuntimeError("internal: a bond joins two bodies")


def rest_lengths(lay):
    dx, a = lay["dx"], lay["a_leaf"]
    return {B_FLEX: dx, B_FLEX_DIAG: math.sqrt(2) * dx, B_LEAF: a, B_LEAF_DIAG: math.sqrt(2) * a}


def derived(sc):
    """Physical constants scaled to dx, positions and IDs that the deck needs."""
    p, lay = sc.params, sc.lay
    dx = lay["dx"]
    s = dx / p["dx_ref"]
    c = sc.counts()
    lf = sc.leaflets
    r0 = rest_lengths(lay)
    return {
        "dx": dx, "h": p["h_over_dx"] * dx, "rho0": p["rho0"], "c0": p["c0"], "mu": p["mu"],
        "mass": p["rho0"] * dx ** 2, "rstar": dx, "Krep": p["Krep_ref"] * s ** 2,
        "Kb_flex": p["Kb_flex"], "Kb_leaf": p["Kb_leaf"],
        "gamma_flex": p["gamma_flex"], "gamma_leaf": p["gamma_leaf"],
        "F_contract": p["F_calib"] * p["F_ref"] * s, "period": p["period"], "yaxis": p["yaxis"],
        "Lx": lay["Lx"], "D": lay["D"], "xvalve1": lay["xtip"][0], "xvalve2": lay["xtip"][1],
        "xflow": lay["XF"][0] + lay["Lf"] / 2,
        "tip_v1_up": lf["leaf_v1_up"]["tip_id"], "tip_v1_lo": lf["leaf_v1_lo"]["tip_id"],
        "tip_v2_up": lf["leaf_v2_up"]["tip_id"], "tip_v2_lo": lf["leaf_v2_lo"]["tip_id"],
        "ymax_lumen": lay["ymax_lumen"],
        "r0_flex": r0[B_FLEX], "r0_flex_diag": r0[B_FLEX_DIAG],
        "r0_leaf": r0[B_LEAF], "r0_leaf_diag": r0[B_LEAF_DIAG],
        "nfluid": c["fluid"], "nsticky": c["sticky"], "nfixed": c["fixed"],
        "nflex": c["flexible"], "nleaf": c["leaflet"], "nanchor": c["anchor"],
        "natoms": sc.natoms, "nbonds": int(len(sc.bonds)),
    }


# (name, style, comment) of valve.params.in, in order; `index` = a -var on the command line wins
PARAM_VARS = [
    ("dx", "equal", "initial particle spacing (m)"),
    ("h", "index", "SPH kernel support radius h = 2.5 dx (m)"),
    ("rho0", "equal", "reference density (kg/m^3)"),
    ("c0", "index", "virtual sound speed (m/s)"),
    ("mu", "index", "dynamic viscosity (Pa s)"),
    ("mass", "equal", "mass per particle, every type: rho0 dx^2 (kg per metre of depth)"),
    ("rstar", "index", "r* of the 12-6 wall repulsion = dx (m)"),
    ("Krep", "index", "12-6 repulsion constant: 1e-4 J * (dx/1e-4)^2 (J per metre)"),
    ("Kb_flex", "index", "flexible wall bond K, LAMMPS harmonic E = K (r-r0)^2 (J/m^2 per m)"),
    ("Kb_leaf", "index", "leaflet bond K, LAMMPS harmonic E = K (r-r0)^2 (J/m^2 per m)"),
    ("gamma_flex", "index", "fix viscous damping of the flexible wall (kg/s)"),
    ("gamma_leaf", "index", "fix viscous damping of the leaflets (kg/s)"),
    ("F_contract", "index", "contraction force per particle: F_calib 0.008 N * dx/1e-4 (N per metre)"),
    ("period", "index", "contraction cycle (s): section 1 first half, section 2 second"),
    ("yaxis", "equal", "y of the channel axis (m)"),
    ("Lx", "equal", "period of the scene in x = box length (m)"),
    ("D", "equal", "lumen diameter between the inner wall layers (m)"),
    ("xvalve1", "equal", "x of the tips of valve 1 (m)"),
    ("xvalve2", "equal", "x of the tips of valve 2 (m)"),
    ("xflow", "equal", "x of the flow-rate cross-section, middle of flexible section 1 (m)"),
    ("tip_v1_up", "equal", "atom ID, lumen-side tip of valve 1 upper leaflet (mol 11)"),
    ("tip_v1_lo", "equal", "atom ID, lumen-side tip of valve 1 lower leaflet (mol 12)"),
    ("tip_v2_up", "equal", "atom ID, lumen-side tip of valve 2 upper leaflet (mol 21)"),
    ("tip_v2_lo", "equal", "atom ID, lumen-side tip of valve 2 lower leaflet (mol 22)"),
    ("ymax_lumen", "equal", "max |y| of the lumen: inner wall at the sinus top (m)"),
    ("r0_flex", "equal", "rest length of bond type 1, flexible axial/transverse = dx (m)"),
    ("r0_flex_diag", "equal", "rest length of bond type 2, flexible diagonal = sqrt(2) dx (m)"),
    ("r0_leaf", "equal", "rest length of bond type 3, leaflet lattice spacing (m)"),
    ("r0_leaf_diag", "equal", "rest length of bond type 4, leaflet diagonal (m)"),
    ("nfluid", "equal", "number of fluid particles (type 1)"),
    ("nsticky", "equal", "number of sticky fluid particles (type 2)"),
    ("nfixed", "equal", "number of fixed wall particles (type 3)"),
    ("nflex", "equal", "number of flexible wall particles incl. their anchors (mol 2, 3)"),
    ("nleaf", "equal", "number of leaflet particles incl. their anchors (mol 11-22)"),
    ("nanchor", "equal", "number of anchored solid particles (type 6)"),
    ("natoms", "equal", "number of particles in valve.data (checked by inputs/valve.in)"),
    ("nbonds", "equal", "number of LSM bonds in valve.data (checked by inputs/valve.in)"),
]


def groups():
    """Group definitions for the deck: LAMMPS `group NAME type ...` / `molecule ...`."""
    leaf = sorted(MOL_LEAF.values())
    return {
        "fluid": {"type": [T_FLUID, T_STICKY]}, "sticky": {"type": [T_STICKY]},
        "nonsticky": {"type": [T_FLUID]}, "fixed": {"type": [T_FIXED]},
        "flexible": {"type": [T_FLEX]}, "leaflet": {"type": [T_LEAF]},
        "anchor": {"type": [T_ANCHOR]}, "solid": {"type": [T_FIXED, T_FLEX, T_LEAF, T_ANCHOR]},
        "lsm_mobile": {"type": [T_FLEX, T_LEAF]},
        "flex1": {"mol": [MOL_FLEX[1]]}, "flex2": {"mol": [MOL_FLEX[2]]},
        "flex_bodies": {"mol": [MOL_FLEX[1], MOL_FLEX[2]]}, "leaflet_bodies": {"mol": leaf},
        "valve1": {"mol": [MOL_LEAF[(1, "up")], MOL_LEAF[(1, "lo")]]},
        "valve2": {"mol": [MOL_LEAF[(2, "up")], MOL_LEAF[(2, "lo")]]},
        **{f"leaf_v{k}_{s}": {"mol": [m]} for (k, s), m in MOL_LEAF.items()},
    }


# ---------------------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------------------

def _g(v):
    return f"{v:.12g}"


def write_data(sc, path):
    lay, dx = sc.lay, sc.lay["dx"]
    p = sc.params
    mass = p["rho0"] * dx ** 2
    n, nb = sc.natoms, len(sc.bonds)
    ids = np.arange(1, n + 1)
    with open(path, "w") as f:
        f.write(f"LAMMPS data file: dmpvalve two-valve vein, preset {p['preset']}, dx = {dx:g} m, "
                f"seed {p['seed']} (python3 -m geometry.valve)\n\n")
        f.write(f"{n} atoms\n{nb} bonds\n6 atom types\n4 bond types\n\n")
        f.write(f"0 {_g(lay['Lx'])} xlo xhi\n{_g(-lay['ybox'])} {_g(lay['ybox'])} ylo yhi\n"
                f"{_g(-0.5 * dx)} {_g(0.5 * dx)} zlo zhi\n\nMasses\n\n")
        for t, name in TYPE_NAMES.items():
            f.write(f"{t} {_g(mass)} # {name}\n")
        f.write("\nAtoms # bond\n\n")
        np.savetxt(f, np.column_stack([ids, sc.mol, sc.type, sc.x, sc.y, np.zeros(n)]),
                   fmt=["%d", "%d", "%d", "%.12g", "%.12g", "%d"])
        f.write("\nBonds\n\n")
        np.savetxt(f, np.column_stack([np.arange(1, nb + 1), sc.bonds[:, 2], sc.bonds[:, 0],
                                       sc.bonds[:, 1]]), fmt="%d")
        f.write("\ndmp_sph_state\n\n")
        state = np.zeros((n, 6))
        state[:, 0], state[:, 1] = ids, p["rho0"]
        np.savetxt(f, state, fmt=["%d", "%.12g", "%d", "%d", "%d", "%d"])


def write_params(sc, path):
    d = derived(sc)
    p = sc.params
    lines = [f"# dmpvalve valve scene, preset {p['preset']}, dx = {d['dx']:g} m, seed {p['seed']}: "
             "written by python3 -m geometry.valve",
             "# SI units, 2D: masses, forces and energies per metre of depth. 'index' variables",
             "# can be overridden with -var NAME VALUE on the lmp command line.",
             "# Types: 1 fluid, 2 sticky, 3 fixed wall, 4 flexible wall, 5 leaflet, 6 anchored.",
             "# Bond types: 1 flexible axial (r0_flex), 2 flexible diagonal, 3 leaflet (r0_leaf),",
             "# 4 leaflet diagonal. Mol IDs: 0 fluid, 1 fixed, 2/3 flexible section 1/2,",
             "# 11/12 valve 1 upper/lower leaflet, 21/22 valve 2 upper/lower leaflet."]
    for name, style, comment in PARAM_VARS:
        v = d[name]
        val = str(v) if isinstance(v, (int, np.integer)) else _g(v)
        lines.append(f"variable {name:<13s} {style:<5s} {val:<22s} # {comment}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def metadata(sc):
    lay = sc.lay
    c = sc.counts()
    table = {k: {"generated": c[k], "table1": TABLE1[k],
                 "rel_diff": (c[k] - TABLE1[k]) / TABLE1[k]}
             for k in ("total", "fluid", "sticky", "fixed", "flexible", "leaflet")}
    per_leaf = [c["per_leaflet"][str(m)] for m in MOL_LEAF.values()]
    table["per_leaflet"] = {"generated": per_leaf, "table1": TABLE1["per_leaflet"]}
    return {
        "generator": "geometry.valve",
        "preset": sc.params["preset"],
        "params": sc.params,
        "derived": derived(sc),
        "layout": {k: lay[k] for k in ("dx", "Lx", "Lv", "Lf", "D", "S", "Ls", "X0", "XF", "xs",
                                       "xtip", "y_base", "theta_deg", "ncol", "a_leaf", "gap",
                                       "ymax_lumen", "ywall_out", "ybox", "band")},
        "counts": c,
        "table1": table if sc.params["dx"] == PRESETS["paper"] else None,
        "encoding": {"types": TYPE_NAMES,
                     "bond_types": {B_FLEX: "flexible axial/transverse (r0 = dx)",
                                    B_FLEX_DIAG: "flexible diagonal (r0 = sqrt(2) dx)",
                                    B_LEAF: "leaflet nearest neighbours (r0 = r0_leaf)",
                                    B_LEAF_DIAG: "leaflet diagonal (r0 = sqrt(2) r0_leaf)"},
                     "mol": {"0": "fluid and sticky", "1": "fixed walls",
                             "2": "flexible section 1 (valve 1 -> valve 2), upper and lower",
                             "3": "flexible section 2 (valve 2 -> image of valve 1)",
                             "11": "valve 1 upper leaflet", "12": "valve 1 lower leaflet",
                             "21": "valve 2 upper leaflet", "22": "valve 2 lower leaflet"}},
        "groups": groups(),
        "bodies": sc.bodies,
        "leaflets": sc.leaflets,
        "near_leaflet": sc.near_leaflet,
        "sticky_draw": sc.sticky_draw,
    }


def write_json(sc, path):
    with open(path, "w") as f:
        json.dump(metadata(sc), f, indent=1)
        f.write("\n")


def write_png(sc, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    lay, dx = sc.lay, sc.lay["dx"]
    colors = {T_FLUID: "#9ecae1", T_STICKY: "#d62728", T_FIXED: "#404040", T_FLEX: "#2ca02c",
              T_LEAF: "#ff7f0e", T_ANCHOR: "#9467bd"}
    fig = plt.figure(figsize=(16, 7.5))
    gs = fig.add_gridspec(2, 2, height_ratios=[1, 2.2], hspace=0.55)
    ax_full = fig.add_subplot(gs[0, :])
    axes = [ax_full, fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[1, 1])]
    h = lay["ybox"]
    views = [(0.0, lay["Lx"]),
             *[(lay["xs"][k] - 4e-3, lay["xtip"][k] + 6e-3) for k in range(2)]]
    from matplotlib.lines import Line2D
    for ax, (x0, x1), title in zip(axes, views, ["whole period (x periodic)", "valve 1", "valve 2"]):
        width_in = ax.get_position().width * fig.get_figwidth()
        d_pt = 0.8 * 72.0 * width_in * dx / (x1 - x0)      # marker diameter ~ dx, in points
        sel = (sc.x >= x0 - dx) & (sc.x <= x1 + dx)
        for t in (T_FLUID, T_STICKY, T_FIXED, T_FLEX, T_LEAF, T_ANCHOR):
            m = sel & (sc.type == t)
            dmin = 0.3 if t in (T_FLUID, T_STICKY) else 1.2     # keep the solids visible
            ax.scatter(sc.x[m] * 1e3, sc.y[m] * 1e3, s=max(d_pt, dmin) ** 2, c=colors[t],
                       linewidths=0, rasterized=True)
        if ax is not ax_full:
            for poly in sc.near_leaflet.values():
                pp = np.asarray(poly) * 1e3
                ax.plot(np.append(pp[:, 0], pp[0, 0]), np.append(pp[:, 1], pp[0, 1]), "k--", lw=0.8)
        ax.set_xlim(x0 * 1e3, x1 * 1e3)
        ax.set_ylim(-h * 1e3, h * 1e3)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_title(title, fontsize=10)
    for k in range(2):
        ax_full.axvline(lay["xtip"][k] * 1e3, color="k", lw=0.5, ls=":")
    ax_full.axvline(derived(sc)["xflow"] * 1e3, color="b", lw=0.5, ls=":")
    handles = [Line2D([], [], ls="", marker="o", ms=6, color=colors[t],
                      label=f"{t} {TYPE_NAMES[t]} ({int(np.sum(sc.type == t))})") for t in colors]
    handles.append(Line2D([], [], ls="--", color="k", lw=0.8, label="near-leaflet region"))
    ax_full.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=7,
                   fontsize=8, frameon=False)
    fig.suptitle(f"dmpvalve valve scene, preset {sc.params['preset']}: dx = {dx * 1e3:g} mm, "
                 f"{sc.natoms} particles, {len(sc.bonds)} bonds; dotted: valve tips, flow section")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_outputs(sc, out, data=True, png=True, quiet=False):
    os.makedirs(out, exist_ok=True)
    files = []
    if data:
        files.append(os.path.join(out, "valve.data"))
        write_data(sc, files[-1])
        progress(f"wrote {files[-1]}", quiet)
    files.append(os.path.join(out, "valve.params.in"))
    write_params(sc, files[-1])
    files.append(os.path.join(out, "valve.json"))
    write_json(sc, files[-1])
    if png:
        files.append(os.path.join(out, "valve.png"))
        write_png(sc, files[-1])
        progress(f"wrote {files[-1]}", quiet)
    return files


# ---------------------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------------------

OVERRIDES = list(SHAPE_DEFAULTS) + list(SCENE_DEFAULTS)
HELP = {
    "D": "lumen diameter between the inner wall layers (m)",
    "valve_length": "x length of each fixed-wall valve region (m)",
    "flex_length": "x length of each flexible section (m)",
    "anchor_offset": "valve region start -> leaflet base and sinus start (m)",
    "leaflet_length": "leaflet base -> tip along its lumen-side layer (m)",
    "tip_gap": "distance between the two lumen-side tips of a valve (m)",
    "sinus_length": "x length of the sinus bulge (m)",
    "sinus_depth": "outward bulge of each wall at the sinus centre (m)",
    "near_band": "width of the near-leaflet band of the analysis region (m)",
    "ymargin": "box margin in y beyond the outer wall layer (m)",
    "sticky_fraction": "fraction of the fluid particles made sticky, in [0, 1)",
    "fluid_clearance": "fluid removed closer than this many dx to a solid",
}


def parse_args(argv):
    ap = argparse.ArgumentParser(
        prog="geometry.valve",
        description="Two-valve periodic vein of Baksamawi et al. (2021): writes valve.data, "
                    "valve.params.in, valve.json and valve.png into --out. Lengths in metres; give "
                    "negative values as --name=-1e-3.")
    ap.add_argument("--preset", choices=list(PRESETS), default="small",
                    help="paper (dx 1e-4 m, Table 1 counts, ~169k particles), small (dx 4e-4, "
                         "~12k), tiny (dx 8e-4, ~3.6k, for tests); default small")
    ap.add_argument("--out", default=None, help="output folder (default build/valve/PRESET)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the sticky-particle draw")
    ap.add_argument("--dx", type=float, default=None, help="particle spacing (overrides the preset)")
    for name in OVERRIDES:
        ap.add_argument("--" + name.replace("_", "-"), dest=name, type=float, default=None,
                        help=f"{HELP[name]}; default {({**SHAPE_DEFAULTS, **SCENE_DEFAULTS})[name]:g}")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="physics parameter: " + ", ".join(PHYSICS_DEFAULTS))
    ap.add_argument("--no-data", action="store_true",
                    help="count only: write valve.params.in and valve.json, no data file, no png")
    ap.add_argument("--no-png", action="store_true", help="skip the preview")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    return ap.parse_args(argv)


def params_from_args(args):
    p = default_params(args.preset)
    p["seed"] = args.seed
    if args.dx is not None:
        p["dx"] = args.dx
    for name in OVERRIDES:
        v = getattr(args, name)
        if v is not None:
            p[name] = v
    for item in args.set:
        name, _, val = item.partition("=")
        if name not in PHYSICS_DEFAULTS or not val:
            raise GeometryError("--set", item, "not NAME=VALUE with a physics parameter",
                                f"use one of {', '.join(PHYSICS_DEFAULTS)}")
        try:
            p[name] = float(val)
        except ValueError:
            raise GeometryError(name, val, "not a number", "give a number") from None
    return p


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    t0 = time.time()
    try:
        p = params_from_args(args)
        sc = build(p, quiet=args.quiet)
    except GeometryError as e:
        print(f"geometry.valve: error: {e}", file=sys.stderr)
        return 2
    out = args.out or os.path.join("build", "valve", args.preset)
    files = write_outputs(sc, out, data=not args.no_data, png=not (args.no_data or args.no_png),
                          quiet=args.quiet)
    c = sc.counts()
    if not args.quiet:
        print(f"geometry.valve: {c['total']} particles (fluid {c['fluid']}, sticky {c['sticky']}, "
              f"fixed {c['fixed']}, flexible {c['flexible']}, leaflets {c['leaflet']}, "
              f"anchored {c['anchor']}), {c['bonds']} bonds; {len(files)} files in {out} "
              f"({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
