"""Building a valve scene in memory: the solids on their lattices, the fluid around them,
the sticky draw, atom IDs and molecules, the spacing checks, and the derived parameters
(what the deck and the analysis take from the scene; geometry.writers writes them)."""
import math
from dataclasses import dataclass, field

import numpy as np

from geometry import rules
from geometry.contract import (B_FLEX, B_FLEX_DIAG, B_LEAF, B_LEAF_DIAG, MOL_FIXED, MOL_FLEX,
                               MOL_FLUID, MOL_LEAF, T_ANCHOR, T_FIXED, T_FLEX, T_FLUID, T_LEAF,
                               T_STICKY, TYPE_NAMES)
from geometry.params import MIN_DIST, N_LEAF_LAYERS, GeometryError, layout, progress
from geometry.shapes import (fixed_wall, flex_strip, inner_wall, lattice_bonds, leaflet,
                             near_leaflet_polygon, periodic_tree)


@dataclass
class GeneratedScene:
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
    sticky_draw: str = "spaced"    # how the sticky particles were drawn (draw_sticky)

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


# The 4-2 attraction (pair dmp/lj42) reaches 3 r* = 3 dx. The sticky particles start on the
# sublattice of the fluid lattice spanned by (3, 1) and (-1, 3) (in dx): its shortest vector
# is sqrt(10) dx = 3.16 dx, outside that reach with a 5% margin, and it holds 1/10 of the
# sites, just above the paper's 9.91%. The densest sublattice with every pair at least 3 dx
# apart holds 1/9, but its shortest vector is 3 dx itself, where the cut-off force jumps
# from 0 to 0.23 eps/r*: any motion would switch it on.
SPACED_REACH = 3.0                 # no two sticky particles start closer than this (dx)
SPACED_PERIOD = 10                 # sites (i, j) with (3 i + j - offset) % 10 == 0


def spaced_candidates(i, j, offset, fx, fy, dx, lay):
    """Fluid sites of the sqrt(10) dx sublattice with the given offset, less one site of each
    pair the periodic x boundary brings within SPACED_REACH dx (a lattice of nx columns wraps
    onto itself only if nx is a multiple of 10)."""
    cand = np.flatnonzero((3 * i + j - offset) % SPACED_PERIOD == 0)
    pairs = periodic_tree(fx[cand], fy[cand], lay).query_pairs(
        SPACED_REACH * dx * (1 - 1e-9), output_type="ndarray")
    return np.delete(cand, np.unique(pairs[:, 1])) if len(pairs) else cand


def draw_sticky(fx, fy, dx, nx, nst, rng, lay, spacing=3.0):
    """Indices of the nst sticky particles among the fluid sites (fx, fy), and the draw used.

    The paper's sticky particles start dispersed, each on its own (its Figure 4 starts at
    mean size 1), and agglomerate as the flow brings them together. A pair that starts
    inside the 4-2 reach (3 dx) is instead pulled together at once, in a fluid at rest
    (doc/agglomeration.md). The draw is the widest of these that `spacing` (dx) asks for
    and the fraction fits:

    * ``spaced`` (spacing > 2): on the sqrt(10) dx sublattice (SPACED_*, its offset drawn
      by the seed among those with room for nst), every pair at least 3.16 dx apart;
    * ``separated`` (spacing > 1): on one of the four 2 dx sublattices (up to ~25%);
    * ``random``: plain random (spacing <= 1, or a fraction no sublattice holds)."""
    i = np.rint(fx / dx - 0.5).astype(np.int64)
    j = np.rint(fy / dx - 0.5).astype(np.int64)
    if spacing > 2.0:
        spaced = [c for c in (spaced_candidates(i, j, off, fx, fy, dx, lay)
                              for off in range(SPACED_PERIOD)) if len(c) >= nst]
        if spaced:
            cand = spaced[rng.integers(len(spaced))]
            return rng.choice(cand, size=nst, replace=False), "spaced"
    if spacing > 1.0:
        a, b = rng.integers(0, 2, size=2)
        cand = (i % 2 == a) & (j % 2 == b)
        if nx % 2:   # odd lattice in x: the sites i = 0 and nx - 1 are neighbours across x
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
    dist, _ = periodic_tree(sx, sy, lay).query(np.column_stack([fx, fy + 2 * lay["ybox"]]), k=1,
                                                distance_upper_bound=p["fluid_clearance"] * dx)
    far = ~np.isfinite(dist)
    fx, fy = fx[far], fy[far]
    nfl = len(fx)
    rng = np.random.default_rng(p["seed"])
    nst = int(round(p["sticky_fraction"] * nfl))
    ftype = np.full(nfl, T_FLUID)
    pick, sticky_draw = draw_sticky(fx, fy, dx, nx, nst, rng, lay, p["sticky_spacing"])
    ftype[pick] = T_STICKY
    progress(f"fluid: {nfl} particles, {nst} of them sticky (seed {p['seed']}, {sticky_draw} "
             f"draw)", quiet)

    # assemble: IDs follow the piece order, then the fluid
    sc = GeneratedScene(params=p, lay=lay, sticky_draw=sticky_draw)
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
    tree = periodic_tree(sc.x, sc.y, lay)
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


def solid_parameters(p, lay=None):
    """The LSM bodies' constants at the scene's dx by the similarity rules (geometry/rules.py):
    spring K, particle mass and density, damping; with the paper-resolution reference
    (dx_ref) they are scaled from and the free lengths both are taken over."""
    lay = lay or layout(p)
    ref = layout(dict(p, dx=p["dx_ref"]))
    dx, dx_ref = lay["dx"], p["dx_ref"]
    m_s = rules.solid_mass(p["m_solid_ref"], dx, dx_ref)
    s_leaf = rules.bending_stiffness_scale(lay["a_leaf"], ref["a_leaf"], lay["leaf_free"],
                                           ref["leaf_free"])
    s_flex = rules.bending_stiffness_scale(dx, dx_ref, lay["flex_free"], ref["flex_free"])
    g = rules.damping_scale(dx, dx_ref)
    return {"Kb_leaf": p["Kb_leaf"] * s_leaf, "Kb_flex": p["Kb_flex"] * s_flex,
            "Kb_leaf_scale": s_leaf, "Kb_flex_scale": s_flex,
            "mass_solid": m_s, "rho_solid": m_s / dx ** 2,
            "gamma_leaf": p["gamma_leaf"] * g, "gamma_flex": p["gamma_flex"] * g,
            # Table 1's k_v read as a dashpot on each spring (bond_style dmp/spring)
            "gamma_bond_leaf": p["gamma_leaf"] * rules.dashpot_scale(s_leaf),
            "gamma_bond_flex": p["gamma_flex"] * rules.dashpot_scale(s_flex),
            "leaf_free": lay["leaf_free"], "flex_free": lay["flex_free"],
            "leaf_free_ref": ref["leaf_free"], "flex_free_ref": ref["flex_free"],
            "a_leaf_ref": ref["a_leaf"]}


def derived(sc):
    """Physical constants scaled to dx, positions and IDs that the deck needs, and the
    scalings and limits the analysis and the benchmarks take from the scene."""
    p, lay = sc.params, sc.lay
    dx = lay["dx"]
    s = rules.length_scale(dx, p["dx_ref"])
    c = sc.counts()
    lf = sc.leaflets
    r0 = rest_lengths(lay)
    mass = p["rho0"] * dx ** 2
    sol = solid_parameters(p, lay)
    return {
        "dx": dx, "h": p["h_over_dx"] * dx, "rho0": p["rho0"], "c0": p["c0"], "mu": p["mu"],
        "mass": mass, "rstar": dx, "Krep": p["Krep_ref"] * rules.energy_scale(dx, p["dx_ref"]),
        "Kb_flex": sol["Kb_flex"], "Kb_leaf": sol["Kb_leaf"],
        "gamma_flex": sol["gamma_flex"], "gamma_leaf": sol["gamma_leaf"],
        "gamma_bond_flex": sol["gamma_bond_flex"], "gamma_bond_leaf": sol["gamma_bond_leaf"],
        "mass_solid": sol["mass_solid"], "rho_solid": sol["rho_solid"],
        "Kb_flex_scale": sol["Kb_flex_scale"], "Kb_leaf_scale": sol["Kb_leaf_scale"],
        "F_contract": p["F_calib"] * p["F_ref"] * s, "period": p["period"], "yaxis": p["yaxis"],
        "Lx": lay["Lx"], "D": lay["D"], "xvalve1": lay["xtip"][0], "xvalve2": lay["xtip"][1],
        "xflow": lay["XF"][0] + lay["Lf"] / 2,
        "tip_v1_up": lf["leaf_v1_up"]["tip_id"], "tip_v1_lo": lf["leaf_v1_lo"]["tip_id"],
        "tip_v2_up": lf["leaf_v2_up"]["tip_id"], "tip_v2_lo": lf["leaf_v2_lo"]["tip_id"],
        "ymax_lumen": lay["ymax_lumen"],
        "r0_flex": r0[B_FLEX], "r0_flex_diag": r0[B_FLEX_DIAG],
        "r0_leaf": r0[B_LEAF], "r0_leaf_diag": r0[B_LEAF_DIAG],
        # the 12-6 fluid-solid repulsion ends at fsi_reach dx (r* 2^(1/6) = its cutoff), the
        # solid-solid contact at the lattice spacing: the bodies start unstressed
        "rstar_fsi": p["fsi_reach"] * dx / 2 ** (1.0 / 6.0), "rstar_contact": dx / 2 ** (1.0 / 6.0),
        "eps_scale": rules.energy_scale(dx, p["dx_ref"]), "F_table1": p["F_ref"] * s,
        "dt_sp": rules.SPRING_STEP(Kb_leaf=sol["Kb_leaf"], mass_solid=sol["mass_solid"]),
        "nfluid": c["fluid"], "nsticky": c["sticky"], "nfixed": c["fixed"],
        "nflex": c["flexible"], "nleaf": c["leaflet"], "nanchor": c["anchor"],
        "natoms": sc.natoms, "nbonds": int(len(sc.bonds)),
    }
