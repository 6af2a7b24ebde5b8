"""The valve scene's parameters: presets, defaults (with their sources, geometry/README.md),
their checks and the layout derived from them."""
import math
import time

from geometry import rules

PRESETS = {"paper": 1.0e-4, "medium": 2.0e-4, "small": 4.0e-4, "tiny": 8.0e-4}

# Table 1 of the paper (dx = 1e-4 m): the counts the paper preset is designed to match.
TABLE1 = {"total": 168676, "fluid": 141030, "sticky": 15520, "fixed": 4972,
          "flexible": 5750, "leaflet": 1404, "per_leaflet": 351}

SHAPE_DEFAULTS = {
    # D and tip_gap are the paper preset's distances between particle centres; at another dx
    # the generator keeps the distances between the solids' surfaces (centre - dx/2), which
    # the fluid sees: centres D + (dx - dx_ref) and tip_gap + (dx - dx_ref) apart
    # (geometry.rules, doc/scaling.md)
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
    # the sticky particles start at least this many dx apart: 3 (the default) is beyond the
    # 4-2 reach 3 r*, so nothing pulls them together in a fluid at rest; 2 is the previous
    # scene's draw, 0 plain random (geometry/build.py, draw_sticky; doc/agglomeration.md)
    "sticky_spacing": 3.0,
    "fluid_clearance": 0.9,    # fluid removed closer than this * dx to any solid particle
    # the fluid-solid 12-6 repulsion ends at this * dx, inside the fluid clearance: the
    # scene starts unstressed (ending at 1 dx, every wall-adjacent fluid particle would
    # start kicked at ~4 m/s)
    "fsi_reach": 0.85,
}
PHYSICS_DEFAULTS = {
    "rho0": 1056.0,        # kg/m^3 (Table 1)
    "c0": 10.0,            # m/s, virtual sound speed
    "mu": 0.0035,          # Pa s
    "h_over_dx": 2.5,      # SPH support radius h = 2.5 dx (Table 1: 2.5e-4 at dx 1e-4)
    "Krep_ref": 1.0e-4,    # J, 12-6 repulsion constant at dx_ref
    "F_ref": 0.008,        # N, contraction force per particle at dx_ref (Table 1)
    "F_calib": 0.2,        # F_contract = F_calib F_ref dx/dx_ref (doc/valve.md, "Calibration of F")
    "dx_ref": 1.0e-4,      # the paper's particle spacing
    # the solids' constants at dx_ref (Table 1); the scene at dx scales them by the similarity
    # rules of geometry/rules.py (bending stiffness, mass and damping per length kept)
    "Kb_flex": 1.0e5,      # LAMMPS harmonic K (E = K (r - r0)^2), flexible wall
    "Kb_leaf": 5.0e6,      # LAMMPS harmonic K, leaflets
    "gamma_flex": 1.0,     # kg/s per particle, fix viscous, flexible wall
    "gamma_leaf": 0.1,     # kg/s per particle, fix viscous, leaflets
    "m_solid_ref": 2.0e-5,  # kg per metre, Table 1 "Mass of each particle (Solid)": the LSM
                           # particles' (the fluid's is rho0 dx^2 = 1.056e-5 kg)
    "period": 3.0,         # s, one contraction cycle (5 cycles in 15 s)
    "yaxis": 0.0,          # y of the axis
}

N_FIXED_LAYERS, N_FLEX_LAYERS, N_LEAF_LAYERS = 3, 3, 2
N_ANCHOR_COLS = 2          # anchored columns at a leaflet base / at each flexible-section end
BASE_CLEARANCE = 2.0       # leaflet base (lumen side) sits this many dx inside the wall line
MIN_SEAL_GAP = 2.0         # rest gap between the tips' centres, at least this many dx
MIN_DIST = 0.5             # no two particles closer than this many dx
SPACED_MAX = math.sqrt(10.0)  # the widest start of the sticky particles (dx), draw_sticky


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

def _positive(p, names, allow_zero=False):
    for name in names:
        v = p[name]
        ok = isinstance(v, (int, float)) and math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
        if not ok:
            need = "non-negative" if allow_zero else "positive"
            raise GeometryError(name, v, f"must be a finite {need} number",
                                f"give a {need} value (SI units)")


# h in particle spacings that pair_style dmp/sph accepts (H_MIN/MAX_SPACINGS,
# src-plugin/pair_dmp_sph_checks.cpp)
H_OVER_DX_RANGE = (1.2, 10.0)


def _workable(p):
    """Values that pass as numbers but give a scene that cannot work: no springs, no wall
    for the fluid, an SPH kernel without neighbours (the near-leaflet band wider than the
    lumen is checked in layout(), once D is)."""
    needs = [("Kb_flex", "the flexible walls need springs (K > 0): without them their "
                          "particles drift apart"),
             ("Kb_leaf", "the leaflets need springs (K > 0): without them their particles "
                         "drift apart"),
             ("Krep_ref", "without the fluid-solid repulsion (K > 0) the fluid passes through "
                          "the walls and the leaflets")]
    for name, problem in needs:
        v = p[name]
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise GeometryError(name, v, problem, f"give a positive K, Table 1's "
                                f"{PHYSICS_DEFAULTS[name]:g} at dx_ref")
    lo, hi = H_OVER_DX_RANGE
    if not lo <= p["h_over_dx"] <= hi:
        raise GeometryError("h_over_dx", p["h_over_dx"], f"the SPH kernel support h must be "
                            f"{lo:g} to {hi:g} particle spacings (below, a particle has almost "
                            f"no neighbours; above, h or dx is in other units); pair_style "
                            f"dmp/sph refuses it", "use Table 1's 2.5")


def layout(p):
    """Checks the parameters and returns the derived layout (dict), or raises GeometryError."""
    _positive(p, ["dx", "D", "valve_length", "flex_length", "leaflet_length", "sinus_length",
                  "near_band", "rho0", "c0", "h_over_dx", "dx_ref", "period", "fluid_clearance",
                  "fsi_reach"])
    _positive(p, ["anchor_offset", "sinus_depth", "ymargin", "mu", "F_ref", "F_calib",
                  "m_solid_ref", "gamma_flex", "gamma_leaf"], allow_zero=True)
    _workable(p)
    dx = float(p["dx"])
    sf = p["sticky_fraction"]
    if not (isinstance(sf, (int, float)) and 0.0 <= sf < 1.0):
        raise GeometryError("sticky_fraction", sf, "must lie in [0, 1)",
                            "give the fraction of fluid particles made sticky, e.g. 0.0991")
    ss = p["sticky_spacing"]
    if not (isinstance(ss, (int, float)) and 0.0 <= ss <= SPACED_MAX):
        raise GeometryError("sticky_spacing", ss, f"must lie in [0, {SPACED_MAX:.4g}] dx (the "
                            f"draws are: plain random, 2 dx apart, or sqrt(10) dx apart, the "
                            f"widest that holds the paper's 10% of sticky particles)",
                            "use 3 (the default: beyond the 4-2 reach), 2 or 0")
    if not (isinstance(p["seed"], int) and p["seed"] >= 0):
        raise GeometryError("seed", p["seed"], "must be a non-negative integer", "e.g. --seed 1")
    if not 0.5 <= p["fluid_clearance"] <= 1.5:
        raise GeometryError("fluid_clearance", p["fluid_clearance"], "must lie in [0.5, 1.5] dx",
                            "use about 0.9")
    if not p["fsi_reach"] < p["fluid_clearance"]:
        raise GeometryError("fsi_reach", p["fsi_reach"], f"the fluid-solid repulsion would reach "
                            f"beyond the fluid clearance {p['fluid_clearance']:g} dx: the scene "
                            f"would start with the fluid next to every wall kicked away",
                            "make fsi_reach smaller than fluid_clearance, e.g. 0.85")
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
    # the solids' surfaces kept where the paper preset has them: centres dx - dx_ref farther
    surf = rules.surface_offset(dx, p["dx_ref"])
    D, S, Ls, a0 = p["D"] + surf, p["sinus_depth"], p["sinus_length"], p["anchor_offset"]
    if a0 < 2 * dx:
        raise GeometryError("anchor_offset", a0, "the leaflet base would touch the flexible "
                            "section before the valve region", f"make anchor_offset >= {2 * dx:g} m")
    if a0 + Ls > Lv - 2 * dx:
        raise GeometryError("sinus_length", Ls, f"sections overlap: the sinus ends at "
                            f"{a0 + Ls:g} m into a valve region of {Lv:g} m (it must end "
                            f"2 dx before the flexible section)",
                            f"make anchor_offset + sinus_length <= valve_length - 2 dx = "
                            f"{Lv - 2 * dx:g} m")
    g0 = p["tip_gap"]
    if not (isinstance(g0, (int, float)) and math.isfinite(g0)) or g0 <= 0:
        raise GeometryError("tip_gap", g0, "the leaflet tips cross the axis",
                            "give a positive gap between the two tips of a valve, e.g. 1e-3 m")
    g = g0 + surf
    # a valve seals when its tips close to contact (1 dx): at rest they must be farther apart
    # than that by a margin, or the valve is shut before it moves (doc/scaling.md)
    if g < MIN_SEAL_GAP * dx:
        raise GeometryError("tip_gap", g0, f"the leaflet tips start {g:g} m apart at dx = {dx:g}"
                            f", less than {MIN_SEAL_GAP:g} dx: the tips' contact (at 1 dx) leaves "
                            f"the valve no room to close",
                            f"make tip_gap >= {MIN_SEAL_GAP * dx - surf:g} m or dx smaller")
    y_base = D / 2 - BASE_CLEARANCE * dx
    drop = y_base - g / 2
    if drop <= 0:
        raise GeometryError("D", p["D"], f"no room for the leaflets: the base ({BASE_CLEARANCE:g} dx "
                            f"inside the wall) is not above the tip (the tips' centres {g:g} m "
                            f"apart at dx = {dx:g})",
                            f"make D > tip_gap + {2 * BASE_CLEARANCE:g} dx = "
                            f"{g0 + 2 * BASE_CLEARANCE * dx:g} m")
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
    if band >= p["D"]:
        raise GeometryError("near_band", band, f"the near-leaflet band is as wide as the lumen "
                            f"(D = {p['D']:g} m): every agglomerate would count as near the "
                            f"leaflets", f"make near_band < D, e.g. "
                            f"{SHAPE_DEFAULTS['near_band']:g} m")
    if g / 2 >= band * (sin_t / cos_t + 1.0 / cos_t):
        raise GeometryError("near_band", band, "the near-leaflet bands of the two leaflets of "
                            "a valve do not meet at the axis (the polygon would split)",
                            f"make near_band > {g / 2 / (sin_t / cos_t + 1 / cos_t):g} m")

    # the flexible strips' inner layer on the fluid lattice ((j + 1/2) dx), nearest to D/2: the
    # moving wall then starts 1 dx from the outermost fluid row, in contact as the paper
    # preset's (where D/2 is on that lattice); off it, the wall would first travel up to
    # 0.9 dx freely and then hit the fluid all at once (doc/scaling.md, "Surfaces")
    y_flex = (math.floor(D / (2 * dx)) + 0.5) * dx
    Lx = 2 * (nv + nf) * dx
    X0 = [0.0, (nv + nf) * dx]                      # start of valve region k (k = 0, 1)
    lay = dict(dx=dx, nv=nv, nf=nf, Lv=Lv, Lf=Lf, Lx=Lx, D=D, S=S, Ls=Ls, X0=X0, surf=surf,
               y_flex=y_flex,
               xs=[x + a0 for x in X0],      # sinus start = leaflet base
               XF=[x + Lv for x in X0],      # start of flexible section k+1
               y_base=y_base, sin_t=sin_t, cos_t=cos_t, theta_deg=math.degrees(math.asin(sin_t)),
               ncol=ncol, a_leaf=a_leaf, L=L, gap=g,
               # free (bending) lengths: last anchored column -> the tip particles' outer
               # surface (half a spacing beyond their centres: the tip column carries a whole
               # particle's load and mass, a continuum beam's end half of it), and between
               # the last anchored columns of a flexible strip (doc/scaling.md)
               leaf_free=(ncol - N_ANCHOR_COLS + 0.5) * a_leaf,
               flex_free=(nf - 2 * N_ANCHOR_COLS + 1) * dx,
               xtip=[x + tip_dx for x in X0], band=band,
               ymax_lumen=D / 2 + S,
               ywall_out=D / 2 + S + (N_FIXED_LAYERS - 1) * dx)
    lay["ybox"] = lay["ywall_out"] + max(p["ymargin"], 2 * dx)
    return lay
