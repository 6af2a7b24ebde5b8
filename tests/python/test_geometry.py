"""geometry.valve: Table 1 counts, scaling with dx, determinism, spacing invariants,
malformed parameters, the scene folder through its loader, and the data file read by lmp
(read_data with the SPH-state section)."""
import json
import math
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import ROOT, run_lmp, summary

from geometry import build, contract, rules, writers
from geometry import params as gp
from geometry import scene as scenes_mod
from geometry.shapes import point_in_polygon

REL_TOL = 0.05          # the paper preset: each count within 5% of Table 1


@pytest.fixture(scope="module")
def scenes():
    return {p: build.build(gp.default_params(p), quiet=True) for p in gp.PRESETS}


def _cli(args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "geometry.valve", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


# --- counts ------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["total", "fluid", "sticky", "fixed", "flexible", "leaflet"])
def test_paper_counts_within_5_percent_of_table1(scenes, kind):
    c = scenes["paper"].counts()
    assert c[kind] == pytest.approx(gp.TABLE1[kind], rel=REL_TOL), (kind, c[kind])


def test_paper_leaflets_351_each_in_two_layers(scenes):
    sc = scenes["paper"]
    for name, lf in sc.leaflets.items():
        assert lf["n"] == pytest.approx(gp.TABLE1["per_leaflet"], rel=REL_TOL), name
        assert lf["n"] % gp.N_LEAF_LAYERS == 0


def test_paper_preset_cli_writes_everything_quickly(tmp_path):
    t0 = time.time()
    res = _cli(["--preset", "paper", "--out", str(tmp_path), "--no-png"])
    elapsed = time.time() - t0
    assert res.returncode == 0, res.stderr
    assert elapsed < 30, f"paper preset took {elapsed:.1f} s"
    meta = json.load(open(tmp_path / "valve.json"))
    for kind, row in meta["table1"].items():
        if kind != "per_leaflet":
            assert abs(row["rel_diff"]) < REL_TOL, (kind, row)
    with open(tmp_path / "valve.data") as f:
        head = [next(f) for _ in range(6)]
    assert head[2].split() == [str(meta["counts"]["total"]), "atoms"]
    assert head[3].split() == [str(meta["counts"]["bonds"]), "bonds"]


@pytest.mark.parametrize("preset,lo,hi", [("small", 8000, 15000), ("tiny", 2000, 4500)])
def test_small_and_tiny_sizes(scenes, preset, lo, hi):
    c = scenes[preset].counts()
    assert lo <= c["total"] <= hi, c["total"]
    assert len(set(c["per_leaflet"].values())) == 1          # the four leaflets alike


def test_same_sticky_fraction_in_every_preset(scenes):
    f = gp.SCENE_DEFAULTS["sticky_fraction"]
    assert f == pytest.approx(15520 / 156550)
    for preset, sc in scenes.items():
        c = sc.counts()
        n = c["fluid"] + c["sticky"]
        assert abs(c["sticky"] - f * n) <= 0.5, preset


def test_same_physical_shape_in_every_preset(scenes):
    """Lengths are physical; the lumen and the tips' rest gap are kept between the solids'
    surfaces, dx/2 beyond their centres (geometry.rules.surface_offset)."""
    ref = scenes["paper"].lay
    for preset, sc in scenes.items():
        lay = sc.lay
        for key in ("Lx", "L"):
            assert lay[key] == pytest.approx(ref[key], rel=1e-9), (preset, key)
        for key, half in (("D", 1), ("gap", 1), ("ymax_lumen", 0.5)):
            assert lay[key] - half * lay["dx"] == pytest.approx(ref[key] - half * ref["dx"],
                                                                rel=1e-9), (preset, key)
        # the rest gap leaves the tips room to close to contact (1 dx) at every preset
        assert lay["gap"] >= gp.MIN_SEAL_GAP * lay["dx"], preset
        for k in range(2):
            assert lay["xs"][k] == pytest.approx(ref["xs"][k], rel=1e-9)
            tip = sc.leaflets[f"leaf_v{k + 1}_up"]["tip_xy"]
            assert tip[1] == pytest.approx(lay["gap"] / 2, rel=1e-9)


# --- scaling -----------------------------------------------------------------------------

@pytest.mark.parametrize("preset", list(gp.PRESETS))
def test_scaling_with_dx(scenes, preset):
    d = build.derived(scenes[preset])
    dx = gp.PRESETS[preset]
    assert d["dx"] == dx
    assert d["mass"] == pytest.approx(1056 * dx ** 2, rel=1e-12)
    assert d["h"] == pytest.approx(2.5 * dx, rel=1e-12)
    assert d["rstar"] == pytest.approx(dx, rel=1e-12)
    assert d["Krep"] == pytest.approx(1e-4 * (dx / 1e-4) ** 2, rel=1e-12)
    assert d["F_contract"] == pytest.approx(gp.PHYSICS_DEFAULTS["F_calib"] * 0.008 * dx / 1e-4,
                                            rel=1e-12)
    if preset == "paper":   # Table 1 values at the paper's dx
        assert d["mass"] == pytest.approx(1.056e-5) and d["h"] == pytest.approx(2.5e-4)
        assert (d["Kb_flex"], d["Kb_leaf"], d["gamma_flex"], d["gamma_leaf"]) == (1e5, 5e6, 1.0, 0.1)
        assert d["mass_solid"] == 2e-5 and d["rho_solid"] == pytest.approx(2000)   # Table 1


def test_solids_keep_the_papers_bending_mass_and_damping_per_length(scenes):
    """The similarity rules of geometry/rules.py: per metre of depth, each body's bending
    stiffness over its free length^4 (D = K a^3 for the 2-layer leaflet, 4.5 K a^3 for the
    3-layer wall), its mass per length and its damping per length are the paper preset's at
    every dx; the no-slip volume m/rho of a solid particle stays dx^2."""
    def per_length(sc):
        d, lay = build.derived(sc), sc.lay
        a = lay["a_leaf"]
        return {"leaf_D_over_L4": d["Kb_leaf"] * a ** 3 / lay["leaf_free"] ** 4,
                "flex_D_over_L4": 4.5 * d["Kb_flex"] * lay["dx"] ** 3 / lay["flex_free"] ** 4,
                "leaf_mass": 2 * d["mass_solid"] / a, "flex_mass": 3 * d["mass_solid"] / lay["dx"],
                "leaf_damping": 2 * d["gamma_leaf"] / a, "flex_damping": 3 * d["gamma_flex"] / lay["dx"]}
    ref = per_length(scenes["paper"])
    for preset, sc in scenes.items():
        got = per_length(sc)
        for k in ("leaf_D_over_L4", "flex_D_over_L4", "flex_mass", "flex_damping"):
            assert got[k] == pytest.approx(ref[k], rel=1e-12), (preset, k)
        # the leaflet's spacing a = L/(ncol - 1) is dx within 1%: so are its mass and damping
        for k in ("leaf_mass", "leaf_damping"):
            assert got[k] == pytest.approx(ref[k], rel=0.01), (preset, k)
        d = build.derived(sc)
        assert d["mass_solid"] / d["rho_solid"] == pytest.approx(sc.lay["dx"] ** 2, rel=1e-12)
        # coarser: softer springs, about (dx_ref/dx)^3 (the free lengths differ by a few %)
        assert d["Kb_leaf"] == pytest.approx(5e6 * (1e-4 / sc.lay["dx"]) ** 3, rel=0.1)


def test_scene_round_trips_through_the_loader(scenes, tmp_path):
    """What the generator writes, geometry.scene.load() reads back: the derived values, the
    counts, the contract (types, groups, type sets) in valve.json and in valve.params.in,
    the leaflets and the near-leaflet regions, and the rules the deck evaluates."""
    assert _cli(["--preset", "tiny", "--out", str(tmp_path), "--no-png", "--quiet"]).returncode == 0
    sc = scenes_mod.load(tmp_path)
    built = scenes["tiny"]
    assert sc.meta["format"] == contract.FORMAT and sc.value("scene_format") == contract.FORMAT
    assert (sc.preset, sc.seed, sc.dx, sc.Lx) == ("tiny", 1, built.lay["dx"], built.lay["Lx"])
    assert sc.derived == build.derived(built)
    assert sc.counts == json.loads(json.dumps(built.counts()))
    # the contract: every type, bond type and group, in both files
    assert sc.types == contract.TYPES
    assert sc.type_names == contract.TYPE_NAMES
    for name, t in contract.TYPES.items():
        assert sc.value(f"type_{name}") == t
    for name, b in contract.BOND_TYPES.items():
        assert sc.value(f"bond_{name}") == b
    for name, (style, ids, _) in contract.GROUPS.items():
        assert sc.groups[name]["style"] == style and sc.groups[name]["ids"] == list(ids)
        assert sc.variables[f"group_{name}"] == ("string", f"{style} {' '.join(map(str, ids))}")
    for name, (types, _) in contract.TYPE_SETS.items():
        assert sc.types_of(name) == types
        lo, hi = min(types), max(types)
        assert sc.variables[f"types_{name}"][1] == (f"{lo}*{hi}" if hi > lo else str(lo))
    assert sc.fluid_types == (contract.T_FLUID, contract.T_STICKY)
    assert set(sc.solid_types) == set(contract.TYPES.values()) - set(sc.fluid_types)
    # every number the deck reads, as written (12 digits; 17 for the exact ones)
    for name, style, _ in writers.PARAM_VARS:
        assert sc.variables[name][0] == style
        rel = 0 if name in writers.EXACT else 1e-11
        assert sc.value(name) == pytest.approx(sc.derived[name], rel=rel, abs=0), name
    assert sc.variables["Krep"][0] == "index" and sc.variables["dx"][0] == "equal"
    tips = {int(sc.value(k)) for k in ("tip_v1_up", "tip_v1_lo", "tip_v2_up", "tip_v2_lo")}
    assert tips == {lf["tip_id"] for lf in sc.leaflets.values()}
    assert sc.leaflets == json.loads(json.dumps(built.leaflets))
    for k, poly in built.near_leaflet.items():
        np.testing.assert_array_equal(sc.near_leaflet[k], np.asarray(poly))
    # the rules: the deck's formulas, and Python's reading of them
    for rule in rules.STEP_RULES:
        assert sc.variables[rule.name] == ("equal", rule.text)
    st = sc.step(respa=1, cfl=0.1)
    assert st["dt_sp"] == pytest.approx(
        1 / math.sqrt(12 * sc.value("Kb_leaf") / sc.value("mass_solid")), rel=1e-12)
    assert sc.value("mass_solid") == pytest.approx(2e-5 * sc.dx / 1e-4, rel=1e-12)
    assert st["dt_ac"] == pytest.approx(0.1 * 2.5 * sc.dx / 10.0, rel=1e-15)
    assert st["dt"] == pytest.approx(min(st["dt_sp"], st["dt_ac"]), rel=1e-14)
    big = sc.step(respa=100, cfl=0.1)
    assert big["dt"] == pytest.approx(big["dt_ac"], rel=1e-14)      # the acoustic limit binds
    assert st["respa"] == 1 and big["respa"] == 100
    assert sc.eps_scale == pytest.approx((sc.dx / 1e-4) ** 2, rel=1e-15)
    assert sc.F_table1 == pytest.approx(0.008 * sc.dx / 1e-4, rel=1e-15)


def test_a_scene_of_another_format_is_refused(tmp_path):
    assert _cli(["--preset", "tiny", "--out", str(tmp_path), "--no-data", "--quiet"]).returncode == 0
    meta = json.load(open(tmp_path / "valve.json"))
    del meta["format"]                                  # as the generator wrote before format 2
    (tmp_path / "valve.json").write_text(json.dumps(meta))
    with pytest.raises(scenes_mod.SceneError, match=f"format 1, this checkout reads format {contract.FORMAT}"):
        scenes_mod.load(tmp_path)
    with pytest.raises(scenes_mod.SceneError, match="no scene in"):
        scenes_mod.load(tmp_path / "nothing")


@pytest.mark.parametrize("preset", ["tiny", "small", "medium", "paper"])
def test_sticky_particles_start_beyond_the_4_2_reach(scenes, preset):
    """Every sticky particle starts beyond the 4-2 reach (3 r* = 3 dx) of every other, across
    the periodic x boundary too: sqrt(10) dx apart at the closest, at the paper's 9.91%. So
    nothing pulls them together before the flow brings them within reach (doc/
    agglomeration.md), and the agglomerate analysis starts at mean size 1, as Fig. 4."""
    from analysis import agglomerates
    sc = scenes[preset]
    st = sc.type == contract.T_STICKY
    dx, lx = sc.lay["dx"], sc.lay["Lx"]
    pos = np.column_stack([sc.x[st], sc.y[st]])
    lo, hi = (0.0, -1.0), (lx, 1.0)
    assert sc.sticky_draw == "spaced"
    n, _ = agglomerates.label_agglomerates(pos, lo, hi, (True, False), 3.16 * dx)
    assert n == len(pos)
    n_close, _ = agglomerates.label_agglomerates(pos, lo, hi, (True, False), 3.17 * dx)
    assert n_close < len(pos)                   # ... and sqrt(10) dx is the closest start
    c = sc.counts()
    assert abs(c["sticky"] - gp.SCENE_DEFAULTS["sticky_fraction"] * (c["fluid"] + c["sticky"])) <= 0.5
    # a plain random draw at the same fraction would put ~40% of them in pairs or larger
    rng = np.random.default_rng(0)
    fl = np.flatnonzero((sc.type == contract.T_STICKY) | (sc.type == contract.T_FLUID))
    rnd = rng.choice(fl, size=len(pos), replace=False)
    n_rnd, _ = agglomerates.label_agglomerates(np.column_stack([sc.x[rnd], sc.y[rnd]]), lo, hi,
                                               (True, False), 1.99 * dx)
    assert n_rnd < 0.9 * len(pos)


@pytest.mark.parametrize("spacing, draw, closest", [(2.0, "separated", 2.0), (0.0, "random", 1.0)])
def test_sticky_spacing_gives_the_closer_draws(spacing, draw, closest):
    """sticky_spacing 2 is the previous scene's draw (2 dx sublattice, inside the 4-2 reach),
    0 a plain random one, whose closest sticky pair are lattice neighbours."""
    from scipy.spatial import cKDTree
    p = gp.default_params("tiny")
    p["sticky_spacing"] = spacing
    sc = build.build(p, quiet=True)
    assert sc.sticky_draw == draw
    st = sc.type == contract.T_STICKY
    d, _ = cKDTree(np.column_stack([sc.x[st], sc.y[st]])).query(
        np.column_stack([sc.x[st], sc.y[st]]), k=2)
    assert d[:, 1].min() / sc.lay["dx"] == pytest.approx(closest, rel=1e-6)


@pytest.mark.parametrize("bad", [3.5, -1.0])
def test_sticky_spacing_beyond_the_draws_is_refused(bad):
    p = gp.default_params("tiny")
    p["sticky_spacing"] = bad
    with pytest.raises(gp.GeometryError, match=r"sticky_spacing = .*must lie in \[0, 3.162\] dx"):
        build.build(p, quiet=True)


def test_sticky_draw_falls_back_to_random_beyond_the_sublattice():
    p = gp.default_params("tiny")
    p["sticky_fraction"] = 0.5
    sc = build.build(p, quiet=True)
    assert sc.sticky_draw == "random"
    c = sc.counts()
    assert abs(c["sticky"] - 0.5 * (c["fluid"] + c["sticky"])) <= 0.5


# --- determinism -------------------------------------------------------------------------

def test_deterministic_by_seed(tmp_path):
    a = build.build(gp.default_params("tiny"), quiet=True)
    b = build.build(gp.default_params("tiny"), quiet=True)
    p2 = gp.default_params("tiny")
    p2["seed"] = 2
    c = build.build(p2, quiet=True)
    for field in ("x", "y", "type", "mol", "bonds"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    np.testing.assert_array_equal(a.x, c.x)
    assert a.counts()["sticky"] == c.counts()["sticky"]
    assert not np.array_equal(a.type, c.type)          # another draw of the sticky ones
    for d in ("one", "two"):
        assert _cli(["--preset", "tiny", "--out", str(tmp_path / d), "--no-png",
                     "--quiet"]).returncode == 0
    for f in ("valve.data", "valve.params.in", "valve.json"):
        assert (tmp_path / "one" / f).read_bytes() == (tmp_path / "two" / f).read_bytes(), f


# --- invariants --------------------------------------------------------------------------

@pytest.mark.parametrize("preset", list(gp.PRESETS))
def test_spacing_bonds_and_bodies(scenes, preset):
    from scipy.spatial import cKDTree
    sc = scenes[preset]
    lay, dx = sc.lay, sc.lay["dx"]
    pts = np.column_stack([np.mod(sc.x, lay["Lx"]), sc.y + 2 * lay["ybox"]])
    tree = cKDTree(pts, boxsize=[lay["Lx"], 8 * lay["ybox"]])
    d, _ = tree.query(pts, k=2)
    assert d[:, 1].min() >= 0.5 * dx                      # no two particles closer than dx/2
    fluid = sc.type <= contract.T_STICKY
    dfs, _ = cKDTree(pts[~fluid], boxsize=[lay["Lx"], 8 * lay["ybox"]]).query(pts[fluid])
    assert dfs.min() >= 0.9 * dx * (1 - 1e-9)             # solids keep off the fluid
    assert np.all(np.abs(sc.y[fluid]) < lay["ymax_lumen"])
    b = sc.bonds
    t1, t2 = sc.type[b[:, 0] - 1], sc.type[b[:, 1] - 1]
    assert np.all(np.isin(t1, [4, 5, 6]) & np.isin(t2, [4, 5, 6]))   # never fluid/fixed
    assert np.all(sc.mol[b[:, 0] - 1] == sc.mol[b[:, 1] - 1])        # never between bodies
    r = np.hypot(sc.x[b[:, 0] - 1] - sc.x[b[:, 1] - 1], sc.y[b[:, 0] - 1] - sc.y[b[:, 1] - 1])
    r0 = build.rest_lengths(lay)
    np.testing.assert_allclose(r, [r0[t] for t in b[:, 2]], rtol=1e-9)
    flex = np.isin(sc.mol[b[:, 0] - 1], [2, 3])
    assert set(b[flex, 2]) == {1, 2} and set(b[~flex, 2]) == {3, 4}
    # anchors: 2 columns at each leaflet base, 2 at each end of each flexible strip
    for lf in sc.leaflets.values():
        assert len(lf["anchor_ids"]) == gp.N_ANCHOR_COLS * gp.N_LEAF_LAYERS
    for name in ("flex1_up", "flex1_lo", "flex2_up", "flex2_lo"):
        lo, hi = sc.bodies[name]["ids"]
        assert np.sum(sc.type[lo - 1:hi] == contract.T_ANCHOR) == 2 * 2 * gp.N_FLEX_LAYERS


@pytest.mark.parametrize("preset", list(gp.PRESETS))
def test_leaflet_tips_and_near_leaflet_regions(scenes, preset):
    sc = scenes[preset]
    for k in (1, 2):
        up, lo = sc.leaflets[f"leaf_v{k}_up"], sc.leaflets[f"leaf_v{k}_lo"]
        gap = math.dist(up["tip_xy"], lo["tip_xy"])
        assert gap == pytest.approx(sc.lay["gap"], rel=1e-9)
        for lf, sgn in ((up, 1), (lo, -1)):
            ids = np.arange(lf["ids"][0], lf["ids"][1] + 1)
            assert sc.y[lf["tip_id"] - 1] * sgn == pytest.approx(np.min(sgn * sc.y[ids - 1]))
            assert sc.x[lf["tip_id"] - 1] == pytest.approx(sc.lay["xtip"][k - 1], rel=1e-12)
            inside = point_in_polygon(sc.x[ids - 1], sc.y[ids - 1],
                                            sc.near_leaflet[f"valve{k}"])
            assert inside.all(), f"leaflet {lf['mol']} leaves its near-leaflet region"
        fl = sc.type <= contract.T_STICKY
        assert point_in_polygon(sc.x[fl], sc.y[fl], sc.near_leaflet[f"valve{k}"]).sum() > 50


# --- malformed parameters ----------------------------------------------------------------

BAD = [
    ({"leaflet_length": 40e-3}, "leaflet_length"),     # longer than fits the valve region
    ({"leaflet_length": 2e-3}, "leaflet_length"),      # cannot reach the gap
    ({"dx": -1e-4}, "dx"),
    ({"dx": 0.0}, "dx"),
    ({"D": 0.0}, "D"),
    ({"D": 1.5e-3}, "D"),                              # no room for base clearance + gap
    ({"flex_length": -48e-3}, "flex_length"),
    ({"flex_length": 1e-3}, "flex_length"),            # fewer columns than its anchors
    ({"sinus_length": 0.0}, "sinus_length"),
    ({"sinus_depth": -1e-3}, "sinus_depth"),
    ({"tip_gap": 2e-4}, "tip_gap"),                    # tips overlap (< 1 dx at tiny)
    ({"tip_gap": -1e-3}, "tip_gap"),                   # tips cross the axis
    ({"sinus_length": 40e-3}, "sinus_length"),         # sinus runs into the flexible section
    ({"sticky_fraction": 1.0}, "sticky_fraction"),
    ({"sticky_fraction": -0.1}, "sticky_fraction"),
    ({"seed": -3}, "seed"),
]


@pytest.mark.parametrize("override,param", BAD, ids=[f"{k}={v}" for (d, _) in BAD for k, v in d.items()])
def test_malformed_parameters_raise(override, param):
    p = gp.default_params("tiny")
    p.update(override)
    with pytest.raises(gp.GeometryError) as exc:
        build.build(p, quiet=True)
    err = exc.value
    assert isinstance(err, ValueError)
    assert err.param == param and err.value == list(override.values())[0]
    msg = str(err)
    assert msg.startswith(f"{param} = ") and repr(err.value) in msg and ";" in msg  # the fix


def test_cli_error_exits_2_and_writes_nothing(tmp_path):
    out = tmp_path / "never"
    res = _cli(["--preset", "tiny", "--out", str(out), "--tip-gap=-1e-3"])
    assert res.returncode == 2
    assert res.stderr.startswith("geometry.valve: error: tip_gap = -0.001")
    assert not out.exists()
    res = _cli(["--preset", "tiny", "--out", str(out), "--set", "nonsense=1"])
    assert res.returncode == 2 and "geometry.valve: error: --set" in res.stderr
    assert not out.exists()


# --- the data file in LAMMPS -------------------------------------------------------------

DECK = """\
units si
dimension 2
boundary p f p
atom_style bond
fix dmp_sph_state all property/atom d_rho d_drho d2_vest 3
read_data valve.data extra/bond/per/atom 8 extra/special/per/atom 30 fix dmp_sph_state NULL dmp_sph_state
include valve.params.in
bond_style harmonic
bond_coeff ${bond_flex} ${Kb_flex} ${r0_flex}
bond_coeff ${bond_flex_diag} ${Kb_flex} ${r0_flex_diag}
bond_coeff ${bond_leaf} ${Kb_leaf} ${r0_leaf}
bond_coeff ${bond_leaf_diag} ${Kb_leaf} ${r0_leaf_diag}
pair_style zero ${dx}
pair_coeff * *
compute r all property/atom d_rho
compute rmin all reduce min c_r
compute rmax all reduce max c_r
thermo_style custom step atoms ebond c_rmin c_rmax
run 0
variable na equal atoms
variable nb equal bonds
variable eb equal ebond
variable rlo equal c_rmin
variable rhi equal c_rmax
print "GEOM atoms=${na} bonds=${nb} ebond=${eb} rhomin=${rlo} rhomax=${rhi}"
"""


def check_deck(sc):
    """DECK and, for every type and molecule the scene names, a group, its count and mass."""
    lines = [DECK]
    for t in sc.type_names:
        lines.append(f"group t{t} type {t}")
    for m in sc.meta["contract"]["molecules"]:
        lines.append(f"group m{m} molecule {m}")
    lines.append("print \"GEOMT " + " ".join(f"t{t}=$(count(t{t}))" for t in sc.type_names) + "\"")
    lines.append("print \"GEOMASS " + " ".join(f"t{t}=$(mass(t{t})/count(t{t}))"
                                               for t in sc.type_names) + "\"")
    lines.append("print \"GEOMM " + " ".join(f"m{m}=$(count(m{m}))"
                                             for m in sc.meta["contract"]["molecules"]) + "\"")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("preset", ["tiny", "small"])
def test_data_file_loads_in_lammps(plugin_built, tmp_path, preset):
    assert _cli(["--preset", preset, "--out", str(tmp_path), "--no-png", "--quiet"]).returncode == 0
    sc = scenes_mod.load(tmp_path)
    (tmp_path / "check.in").write_text(check_deck(sc))
    res = run_lmp("check.in", cwd=str(tmp_path), timeout=300)
    c = sc.counts
    g = summary(res.stdout, "GEOM")
    assert (g["atoms"], g["bonds"]) == (c["total"], c["bonds"])
    assert abs(g["ebond"]) < 1e-12          # every spring starts at its rest length
    # the fluid and fixed wall at rho0, the LSM bodies at their own density (mass_solid/dx^2)
    assert g["rhomin"] == pytest.approx(sc.derived["rho_solid"], rel=1e-12)
    assert g["rhomax"] == 1056
    # fluid and fixed wall: rho0 dx^2; the LSM bodies: mass_solid (the paper's mass per length)
    masses = summary(res.stdout, "GEOMASS")
    assert len(masses) == len(sc.types)
    for name, m in masses.items():
        want = "mass_solid" if int(name[1:]) in contract.LSM_TYPES else "mass"
        assert m == pytest.approx(sc.derived[want], rel=1e-12), name
    t = summary(res.stdout, "GEOMT")
    assert {int(k[1:]): int(v) for k, v in t.items()} == {int(k): v for k, v in c["per_type"].items()}
    m = summary(res.stdout, "GEOMM")
    assert {int(k[1:]): int(v) for k, v in m.items()} == {int(k): v for k, v in c["per_mol"].items()}


@pytest.mark.parametrize("preset, n", [("tiny", 1), ("small", 2), ("medium", 3), ("paper", 6)])
def test_respa_auto_takes_the_fewest_springs_steps(scenes, preset, n):
    """respa auto (the deck's default): the fewest springs' sub-steps N with N dt_sp >= dt_ac,
    so that dt is the acoustic limit of the preset's default density rule (ab2, 0.125
    h/c0): none at tiny, where the springs' step (~ dx^2) is longer than the fluid's (~ dx),
    two at small."""
    from dmpvalve.lmp import deck_defaults
    from dmpvalve.paths import VALVE_DECK
    d = build.derived(scenes[preset])
    vals = {k: d[k] for k in ("Kb_leaf", "mass_solid", "h", "c0")}
    deck = deck_defaults(VALVE_DECK)
    assert deck["respa"] == "auto"
    cfl = rules.default_step(preset, deck["density"], deck["cfl"])[1]
    st = rules.steps(vals, respa="auto", cfl=cfl)
    assert st["respa"] == n
    assert (n - 1) * st["dt_sp"] < st["dt_ac"] <= n * st["dt_sp"]
    assert st["dt"] == st["dt_ac"]
    assert rules.steps(vals, respa=n, cfl=cfl) == st
