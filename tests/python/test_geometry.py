"""geometry.valve: Table 1 counts, scaling with dx, determinism, spacing invariants,
malformed parameters, and the data file read by lmp (read_data with the SPH-state section)."""
import json
import math
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import ROOT, run_lmp, summary

from geometry import valve

REL_TOL = 0.05          # the paper preset: each count within 5% of Table 1


@pytest.fixture(scope="module")
def scenes():
    return {p: valve.build(valve.default_params(p), quiet=True) for p in valve.PRESETS}


def _cli(args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "geometry.valve", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def _read_params_in(path):
    out = {}
    for ln in open(path):
        if ln.startswith("variable "):
            _, name, style, val = ln.split("#")[0].split()
            out[name] = (style, float(val))
    return out


# --- counts ------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["total", "fluid", "sticky", "fixed", "flexible", "leaflet"])
def test_paper_counts_within_5_percent_of_table1(scenes, kind):
    c = scenes["paper"].counts()
    assert c[kind] == pytest.approx(valve.TABLE1[kind], rel=REL_TOL), (kind, c[kind])


def test_paper_leaflets_351_each_in_two_layers(scenes):
    sc = scenes["paper"]
    for name, lf in sc.leaflets.items():
        assert lf["n"] == pytest.approx(valve.TABLE1["per_leaflet"], rel=REL_TOL), name
        assert lf["n"] % valve.N_LEAF_LAYERS == 0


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
    f = valve.SCENE_DEFAULTS["sticky_fraction"]
    assert f == pytest.approx(15520 / 156550)
    for preset, sc in scenes.items():
        c = sc.counts()
        n = c["fluid"] + c["sticky"]
        assert abs(c["sticky"] - f * n) <= 0.5, preset


def test_same_physical_shape_in_every_preset(scenes):
    ref = scenes["paper"].lay
    for preset, sc in scenes.items():
        lay = sc.lay
        for key in ("Lx", "D", "ymax_lumen", "gap", "L"):
            assert lay[key] == pytest.approx(ref[key], rel=1e-9), (preset, key)
        for k in range(2):
            assert lay["xs"][k] == pytest.approx(ref["xs"][k], rel=1e-9)
            tip = sc.leaflets[f"leaf_v{k + 1}_up"]["tip_xy"]
            assert tip[1] == pytest.approx(lay["gap"] / 2, rel=1e-9)


# --- scaling -----------------------------------------------------------------------------

@pytest.mark.parametrize("preset", list(valve.PRESETS))
def test_scaling_with_dx(scenes, preset):
    d = valve.derived(scenes[preset])
    dx = valve.PRESETS[preset]
    assert d["dx"] == dx
    assert d["mass"] == pytest.approx(1056 * dx ** 2, rel=1e-12)
    assert d["h"] == pytest.approx(2.5 * dx, rel=1e-12)
    assert d["rstar"] == pytest.approx(dx, rel=1e-12)
    assert d["Krep"] == pytest.approx(1e-4 * (dx / 1e-4) ** 2, rel=1e-12)
    assert d["F_contract"] == pytest.approx(0.2 * 0.008 * dx / 1e-4, rel=1e-12)
    assert (d["Kb_flex"], d["Kb_leaf"], d["gamma_flex"], d["gamma_leaf"]) == (1e5, 5e6, 1.0, 0.1)
    if preset == "paper":   # Table 1 values at the paper's dx
        assert d["mass"] == pytest.approx(1.056e-5) and d["h"] == pytest.approx(2.5e-4)


def test_params_in_matches_json(tmp_path):
    assert _cli(["--preset", "tiny", "--out", str(tmp_path), "--no-png", "--quiet"]).returncode == 0
    pin = _read_params_in(tmp_path / "valve.params.in")
    meta = json.load(open(tmp_path / "valve.json"))
    for name, _, _ in valve.PARAM_VARS:
        assert pin[name][1] == pytest.approx(meta["derived"][name], rel=1e-10), name
    assert pin["Krep"][0] == "index" and pin["dx"][0] == "equal"
    tips = {int(pin[k][1]) for k in ("tip_v1_up", "tip_v1_lo", "tip_v2_up", "tip_v2_lo")}
    assert tips == {lf["tip_id"] for lf in meta["leaflets"].values()}


@pytest.mark.parametrize("preset", ["tiny", "small"])
def test_sticky_particles_start_apart(scenes, preset):
    """Every sticky particle starts on its own: no two closer than 2 dx (across the periodic
    x boundary too), so the agglomerate analysis starts at mean size 1, as the paper's Fig. 4."""
    from analysis import agglomerates
    sc = scenes[preset]
    st = sc.type == valve.T_STICKY
    dx, lx = sc.lay["dx"], sc.lay["Lx"]
    pos = np.column_stack([sc.x[st], sc.y[st]])
    lo, hi = (0.0, -1.0), (lx, 1.0)
    n, _ = agglomerates.label_agglomerates(pos, lo, hi, (True, False), 1.99 * dx)
    assert n == len(pos) and sc.sticky_draw == "separated"
    # a plain random draw at the same fraction would put ~40% of them in pairs or larger
    rng = np.random.default_rng(0)
    fl = np.flatnonzero((sc.type == valve.T_STICKY) | (sc.type == valve.T_FLUID))
    rnd = rng.choice(fl, size=len(pos), replace=False)
    n_rnd, _ = agglomerates.label_agglomerates(np.column_stack([sc.x[rnd], sc.y[rnd]]), lo, hi,
                                               (True, False), 1.99 * dx)
    assert n_rnd < 0.9 * len(pos)


def test_sticky_draw_falls_back_to_random_beyond_the_sublattice():
    p = valve.default_params("tiny")
    p["sticky_fraction"] = 0.5
    sc = valve.build(p, quiet=True)
    assert sc.sticky_draw == "random"
    c = sc.counts()
    assert abs(c["sticky"] - 0.5 * (c["fluid"] + c["sticky"])) <= 0.5


# --- determinism -------------------------------------------------------------------------

def test_deterministic_by_seed(tmp_path):
    a = valve.build(valve.default_params("tiny"), quiet=True)
    b = valve.build(valve.default_params("tiny"), quiet=True)
    p2 = valve.default_params("tiny")
    p2["seed"] = 2
    c = valve.build(p2, quiet=True)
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

@pytest.mark.parametrize("preset", list(valve.PRESETS))
def test_spacing_bonds_and_bodies(scenes, preset):
    from scipy.spatial import cKDTree
    sc = scenes[preset]
    lay, dx = sc.lay, sc.lay["dx"]
    pts = np.column_stack([np.mod(sc.x, lay["Lx"]), sc.y + 2 * lay["ybox"]])
    tree = cKDTree(pts, boxsize=[lay["Lx"], 8 * lay["ybox"]])
    d, _ = tree.query(pts, k=2)
    assert d[:, 1].min() >= 0.5 * dx                      # no two particles closer than dx/2
    fluid = sc.type <= valve.T_STICKY
    dfs, _ = cKDTree(pts[~fluid], boxsize=[lay["Lx"], 8 * lay["ybox"]]).query(pts[fluid])
    assert dfs.min() >= 0.9 * dx * (1 - 1e-9)             # solids keep off the fluid
    assert np.all(np.abs(sc.y[fluid]) < lay["ymax_lumen"])
    b = sc.bonds
    t1, t2 = sc.type[b[:, 0] - 1], sc.type[b[:, 1] - 1]
    assert np.all(np.isin(t1, [4, 5, 6]) & np.isin(t2, [4, 5, 6]))   # never fluid/fixed
    assert np.all(sc.mol[b[:, 0] - 1] == sc.mol[b[:, 1] - 1])        # never between bodies
    r = np.hypot(sc.x[b[:, 0] - 1] - sc.x[b[:, 1] - 1], sc.y[b[:, 0] - 1] - sc.y[b[:, 1] - 1])
    r0 = valve.rest_lengths(lay)
    np.testing.assert_allclose(r, [r0[t] for t in b[:, 2]], rtol=1e-9)
    flex = np.isin(sc.mol[b[:, 0] - 1], [2, 3])
    assert set(b[flex, 2]) == {1, 2} and set(b[~flex, 2]) == {3, 4}
    # anchors: 2 columns at each leaflet base, 2 at each end of each flexible strip
    for lf in sc.leaflets.values():
        assert len(lf["anchor_ids"]) == valve.N_ANCHOR_COLS * valve.N_LEAF_LAYERS
    for name in ("flex1_up", "flex1_lo", "flex2_up", "flex2_lo"):
        lo, hi = sc.bodies[name]["ids"]
        assert np.sum(sc.type[lo - 1:hi] == valve.T_ANCHOR) == 2 * 2 * valve.N_FLEX_LAYERS


@pytest.mark.parametrize("preset", list(valve.PRESETS))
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
            inside = valve.point_in_polygon(sc.x[ids - 1], sc.y[ids - 1],
                                            sc.near_leaflet[f"valve{k}"])
            assert inside.all(), f"leaflet {lf['mol']} leaves its near-leaflet region"
        fl = sc.type <= valve.T_STICKY
        assert valve.point_in_polygon(sc.x[fl], sc.y[fl], sc.near_leaflet[f"valve{k}"]).sum() > 50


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
    p = valve.default_params("tiny")
    p.update(override)
    with pytest.raises(valve.GeometryError) as exc:
        valve.build(p, quiet=True)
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
bond_coeff 1 ${Kb_flex} ${r0_flex}
bond_coeff 2 ${Kb_flex} ${r0_flex_diag}
bond_coeff 3 ${Kb_leaf} ${r0_leaf}
bond_coeff 4 ${Kb_leaf} ${r0_leaf_diag}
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
group t1 type 1
group t2 type 2
group t3 type 3
group t4 type 4
group t5 type 5
group t6 type 6
group m0 molecule 0
group m1 molecule 1
group m2 molecule 2
group m3 molecule 3
group m11 molecule 11
group m12 molecule 12
group m21 molecule 21
group m22 molecule 22
variable mass1 equal mass(t1)/count(t1)
variable mass6 equal mass(t6)/count(t6)
print "GEOM atoms=${na} bonds=${nb} ebond=${eb} rhomin=${rlo} rhomax=${rhi} mass1=${mass1} mass6=${mass6}"
print "GEOMT t1=$(count(t1)) t2=$(count(t2)) t3=$(count(t3)) t4=$(count(t4)) t5=$(count(t5)) t6=$(count(t6))"
print "GEOMM m0=$(count(m0)) m1=$(count(m1)) m2=$(count(m2)) m3=$(count(m3)) m11=$(count(m11)) m12=$(count(m12)) m21=$(count(m21)) m22=$(count(m22))"
"""


@pytest.mark.parametrize("preset", ["tiny", "small"])
def test_data_file_loads_in_lammps(plugin_built, tmp_path, preset):
    assert _cli(["--preset", preset, "--out", str(tmp_path), "--no-png", "--quiet"]).returncode == 0
    (tmp_path / "check.in").write_text(DECK)
    res = run_lmp("check.in", cwd=str(tmp_path), timeout=300)
    meta = json.load(open(tmp_path / "valve.json"))
    c = meta["counts"]
    g = summary(res.stdout, "GEOM")
    assert (g["atoms"], g["bonds"]) == (c["total"], c["bonds"])
    assert abs(g["ebond"]) < 1e-12          # every spring starts at its rest length
    assert g["rhomin"] == g["rhomax"] == 1056
    assert g["mass1"] == pytest.approx(meta["derived"]["mass"]) == g["mass6"]
    t = summary(res.stdout, "GEOMT")
    assert {int(k[1:]): int(v) for k, v in t.items()} == {int(k): v for k, v in c["per_type"].items()}
    m = summary(res.stdout, "GEOMM")
    assert {int(k[1:]): int(v) for k, v in m.items()} == {int(k): v for k, v in c["per_mol"].items()}
