"""analysis/agglomerates.py: hand-built dumps, and agreement with LAMMPS's compute cluster/atom."""
import csv
import math
import os

import numpy as np
import pytest

from conftest import ROOT, run_lmp, summary

from analysis import agglomerates as ag
from analysis.dumps import read_dump, scan_headers

DECK = os.path.join(ROOT, "examples", "agglomeration_box", "agglomeration_box.in")
RSTAR = 1e-4
CUT = math.sqrt(10.0 / 3.0) * RSTAR
# a box not starting at 0, so that MDAnalysis's shift by -lo matters
LO, HI = (-1.0e-3, -0.5e-3, -5e-5), (1.0e-3, 1.5e-3, 5e-5)


def write_dump(path, frames, lo=LO, hi=HI, flags="pp ff pp", time_header=False):
    """frames: list of (step, types, xy); ids 1..n; columns id type x y z."""
    with open(path, "w") as f:
        for k, (step, types, xy) in enumerate(frames):
            if time_header:
                f.write(f"ITEM: TIME\n{step * 1e-6:.10g}\n")
            f.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(types)}\n")
            f.write(f"ITEM: BOX BOUNDS {flags}\n")
            for d in range(3):
                f.write(f"{lo[d]:.16e} {hi[d]:.16e}\n")
            f.write("ITEM: ATOMS id type x y z\n")
            for i, (t, (x, y)) in enumerate(zip(types, xy)):
                f.write(f"{i + 1} {t} {x:.12g} {y:.12g} 0\n")
    return str(path)


def one_frame(tmp_path, types, xy, name="c.dump", reader="auto", **kw):
    """Rows of the analysis of a one-frame dump, and the last frame's labels."""
    path = write_dump(tmp_path / name, [(0, types, xy)], **kw)
    rows, dists, frame, labels = ag.analyse(path, CUT, reader=reader)
    return rows[0], dists[0], frame, labels


READERS = ("mdanalysis", "numpy")


@pytest.mark.parametrize("reader", READERS)
def test_chain_across_the_periodic_x_boundary_is_one_agglomerate(tmp_path, reader):
    n = 8
    x = HI[0] - 5.25 * RSTAR + 1.5 * RSTAR * np.arange(n)      # crosses x = HI[0]
    x = np.where(x >= HI[0], x - (HI[0] - LO[0]), x)            # wrapped, as LAMMPS dumps
    xy = np.column_stack([x, np.full(n, 0.3e-3)])
    row, dist, frame, _ = one_frame(tmp_path, [2] * n, xy, reader=reader)
    assert frame.reader == reader
    np.testing.assert_allclose(frame.pos, xy, rtol=0, atol=1e-9)   # the -lo shift undone
    assert row["n_agglomerates"] == 1 and row["largest"] == n and row["mean_size"] == n
    # the same chain across y, which is not periodic (ff): two pieces
    yy = LO[1] + 0.25 * RSTAR + 1.5 * RSTAR * np.arange(n) - 3 * 1.5 * RSTAR
    yy = np.where(yy < LO[1], yy + (HI[1] - LO[1]), yy)
    xy = np.column_stack([np.zeros(n), yy])
    row, *_ = one_frame(tmp_path, [2] * n, xy, name="y.dump", reader=reader)
    assert row["n_agglomerates"] == 2 and row["largest"] == 5
    # ... and one when y is periodic too
    row, *_ = one_frame(tmp_path, [2] * n, xy, name="yp.dump", reader=reader,
                        flags="pp pp pp")
    assert row["n_agglomerates"] == 1


@pytest.mark.parametrize("reader", READERS)
def test_isolated_particle_is_size_one_and_the_mean_counts_singles(tmp_path, reader):
    # a triangle of 3 (spacing 1.4 r*), two singles far apart, one non-sticky particle
    tri = np.array([[0.0, 0.0], [1.4, 0.0], [0.7, 1.2]]) * RSTAR
    singles = np.array([[5.0, 5.0], [-5.0, 8.0]]) * RSTAR
    xy = np.vstack([tri, singles, [[9.0, 0.0]]])
    row, dist, _, labels = one_frame(tmp_path, [2, 2, 2, 2, 2, 1], xy, reader=reader)
    assert row["n_sticky"] == 5 and row["n_agglomerates"] == 3 and row["n_singles"] == 2
    assert row["mean_size"] == pytest.approx(5 / 3)
    assert row["largest"] == 3
    assert dist.tolist() == [0, 2, 0, 1]
    # one particle alone
    row, dist, _, _ = one_frame(tmp_path, [2], [[0.0, 0.0]], name="one.dump", reader=reader)
    assert (row["n_agglomerates"], row["mean_size"], row["largest"]) == (1, 1.0, 1)


@pytest.mark.parametrize("reader", READERS)
@pytest.mark.parametrize("factor, expected", [(1.01, 2), (0.99, 1)])
def test_two_clusters_just_beyond_or_inside_the_cutoff(tmp_path, reader, factor, expected):
    """Closest members at factor x cutoff, along a diagonal and across the x boundary."""
    pair = np.array([[0.0, 0.0], [-1.4 * RSTAR, 0.0]])
    u = np.array([math.cos(0.3), math.sin(0.3)])
    a = pair + [HI[0] - 0.5 * CUT * factor * u[0], 0.2e-3]
    b = -pair + a[0] + factor * CUT * u
    xy = np.vstack([a, b])
    xy[:, 0] = np.where(xy[:, 0] >= HI[0], xy[:, 0] - (HI[0] - LO[0]), xy[:, 0])
    row, *_ = one_frame(tmp_path, [2] * 4, xy, reader=reader)
    assert row["n_agglomerates"] == expected
    assert row["mean_size"] == 4 / expected


def test_non_sticky_particles_never_join(tmp_path):
    # sticky - fluid - sticky at r* spacing: the two sticky ones are 2 r* > cutoff apart
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, -1.0]]) * RSTAR
    row, dist, frame, _ = one_frame(tmp_path, [2, 1, 2, 3, 5], xy)
    assert row["n_sticky"] == 2 and row["n_agglomerates"] == 2 and row["largest"] == 1
    assert frame.ids.tolist() == [1, 3]
    # with the fluid particle made sticky it bridges them
    row, *_ = one_frame(tmp_path, [2, 2, 2, 3, 5], xy, name="b.dump")
    assert row["n_agglomerates"] == 1 and row["largest"] == 3
    # another sticky type by option
    path = write_dump(tmp_path / "d.dump", [(0, [2, 1, 2, 1, 1], xy)])
    rows, *_ = ag.analyse(path, CUT, sticky_type=1)
    assert rows[0]["n_sticky"] == 3 and rows[0]["n_agglomerates"] == 1


def test_cutoff_is_the_inflection_point_of_the_4_2_potential():
    r = np.linspace(1.0, 3.0, 200001) * RSTAR
    force = 8 / r * (2 * (RSTAR / r) ** 4 - (RSTAR / r) ** 2)       # eps = 1
    assert r[np.argmin(force)] == pytest.approx(ag.default_cutoff(RSTAR), rel=1e-4)
    assert math.sqrt(2) * RSTAR < ag.default_cutoff(RSTAR) < 3 * RSTAR


def test_periodic_centres_and_near_region_rules(tmp_path):
    """Centre rule against any-member rule, with a cluster across the periodic x boundary
    whose centre lies on the boundary (a plain mean would put it mid-box)."""
    s = 1.4 * RSTAR
    across = np.array([[HI[0] - 0.5 * s, 0.0], [LO[0] + 0.5 * s, 0.0]])
    poking = np.array([[0.0, 0.5e-3], [s, 0.5e-3], [2 * s, 0.5e-3]])    # only [0] inside
    far = np.array([[0.0, 1.2e-3]])
    xy = np.vstack([across, poking, far])
    polys = {"edge": [[HI[0] - 1e-4, -1e-4], [HI[0] + 1e-4, -1e-4], [HI[0] + 1e-4, 1e-4],
                      [HI[0] - 1e-4, 1e-4]],
             "side": [[-1e-4, 0.4e-3], [0.5e-4, 0.4e-3], [0.5e-4, 0.6e-3], [-1e-4, 0.6e-3]]}
    polys = {k: np.asarray(v) for k, v in polys.items()}
    dump = write_dump(tmp_path / "r.dump", [(0, [2] * 6, xy)])
    rows, *_ = ag.analyse(dump, CUT, polygons=polys, region_rule="centre")
    r = rows[0]
    assert (r["n_agglomerates"], r["n_near"], r["mean_near"], r["n_far"]) == (3, 1, 2.0, 2)
    assert r["mean_far"] == pytest.approx(2.0) and r["largest_far"] == 3
    rows, *_ = ag.analyse(dump, CUT, polygons=polys, region_rule="any")
    r = rows[0]
    assert (r["n_near"], r["mean_near"], r["largest_near"], r["n_far"], r["mean_far"]) == \
        (2, 2.5, 3, 1, 1.0)


def test_cli_takes_rstar_type_and_regions_from_the_scene(tiny_scene, tmp_path):
    """--scene: the cutoff from the scene's r*, its sticky type, its near-leaflet polygons.
    A pair of sticky particles 1.5 r* apart just behind valve 1's upper tip (inside its
    region), a single one on the axis between the valves, a non-sticky one beside it."""
    sc = tiny_scene
    tip = np.array(sc.leaflets["leaf_v1_up"]["tip_xy"])
    inside = tip + [0.0, 1.5 * sc.dx]
    xy = np.array([inside, inside + [1.5 * sc.rstar, 0.0],
                   [sc.derived["xflow"], 0.0], [sc.derived["xflow"], 1.5 * sc.rstar]])
    assert ag.inside_regions(xy[:2], sc.near_leaflet, (0, -1), (sc.Lx, 1), (True, False)).all()
    st, fl = sc.types["sticky"], sc.types["fluid"]
    dump = write_dump(tmp_path / "v.dump", [(0, [st, st, st, fl], xy)],
                      lo=(0.0, -0.01, -5e-4), hi=(sc.Lx, 0.01, 5e-4))
    out = tmp_path / "out"
    # a hand-made dump, not a run of the scene: its r*, types and regions all the same
    assert ag.main([dump, "--scene", sc.folder, "--no-scene-check", "--out", str(out),
                    "--quiet"]) == 0
    with open(out / "v_agglomerates.csv") as f:
        row = next(csv.DictReader(f))
    assert (int(row["n_sticky"]), int(row["n_agglomerates"])) == (3, 2)
    assert (int(row["n_near"]), float(row["mean_near"]), int(row["n_far"])) == (1, 2.0, 1)


def test_cli_series_distribution_plot_and_time_headers(tmp_path, capsys):
    """Three frames (a dump with dump_modify time yes headers, which MDAnalysis 2.4 cannot
    read: the numpy reader takes it); singles merging into one cluster."""
    n = 6
    xs = [np.column_stack([np.arange(n) * f * RSTAR, np.zeros(n)]) for f in (3.0, 1.7, 1.2)]
    frames = [(1000 * k, [2] * n, xy) for k, xy in enumerate(xs)]
    dump = write_dump(tmp_path / "t.dump", frames, time_header=True)
    assert not ag.mdanalysis_can_read(scan_headers(dump))
    out = tmp_path / "o"
    assert ag.main([dump, "--out", str(out)]) == 0
    printed = capsys.readouterr()
    assert "frame 3/3" in printed.err
    assert "AGGLOMERATES frames=3 timestep=2000 sticky=6 clusters=1" in printed.out
    with open(out / "t_agglomerates.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["n_agglomerates"]) for r in rows] == [6, 1, 1]
    assert [float(r["mean_size"]) for r in rows] == [1.0, 6.0, 6.0]
    assert float(rows[1]["time"]) == pytest.approx(1e-3)
    assert rows[0]["mean_near"] == "nan"
    with open(out / "t_sizes.csv") as f:
        assert list(csv.reader(f)) == [["size", "count"], ["6", "1"]]
    with open(out / "t_sizes_all.csv") as f:
        assert list(csv.reader(f))[1] == ["0", "0", "1", "6"]
    assert os.path.getsize(out / "t_mean_size.png") > 1000
    # the same frames without time headers go through MDAnalysis; --dt gives the time
    dump2 = write_dump(tmp_path / "u.dump", frames)
    assert ag.mdanalysis_can_read(scan_headers(dump2))
    assert ag.main([dump2, "--out", str(out), "--dt", "2e-6", "--quiet"]) == 0
    with open(out / "u_agglomerates.csv") as f:
        assert float(list(csv.DictReader(f))[2]["time"]) == pytest.approx(4e-3)


def _c_clus_partition(d):
    sticky = d["type"] == 2
    return ag.partition(d["id"][sticky].astype(int), d["c_clus"][sticky].astype(int))


@pytest.mark.parametrize("variables", [dict(eps=1e-6, steps=3000),
                                       dict(eps=1e-5, steps=2000, obstacle="yes")],
                         ids=["eps1e-6", "eps1e-5-obstacle"])
def test_same_partition_as_compute_cluster_atom(plugin_built, tmp_path, variables):
    res = run_lmp(DECK, variables, cwd=tmp_path)
    s = summary(res.stdout, "AGGLOMERATION")
    dump = str(tmp_path / f"agglomeration_eps{variables['eps']}.dump")
    d = read_dump(dump)
    lammps = _c_clus_partition(d)
    assert len(lammps) == s["clusters"]
    assert len(lammps) < s["sticky"]           # something did agglomerate
    # the deck's dump (id type x y c_clus, no z column): the numpy reader
    headers = scan_headers(dump)
    assert headers[0].periodic == (True, True, True)
    assert not ag.mdanalysis_can_read(headers)
    rows, _, frame, labels = ag.analyse(dump, ag.default_cutoff(RSTAR))
    assert frame.reader == "numpy"
    assert ag.partition(frame.ids, labels) == lammps
    assert rows[0]["n_agglomerates"] == s["clusters"] and rows[0]["largest"] == s["largest"]
    assert rows[0]["mean_size"] == pytest.approx(s["mean_size"], abs=1e-4)
    # the same positions as 'id type x y z' (shifted box): the MDAnalysis reader
    h = headers[0]
    shift = np.array([-0.7e-3, 0.4e-3])
    xy = np.column_stack([d["x"], d["y"]]) + shift
    copy = write_dump(tmp_path / "copy.dump", [(h.step, d["type"].astype(int), xy)],
                      lo=tuple(h.lo[:2] + shift) + (h.lo[2],),
                      hi=tuple(h.hi[:2] + shift) + (h.hi[2],), flags="pp pp pp")
    rows2, _, frame2, labels2 = ag.analyse(copy, ag.default_cutoff(RSTAR))
    assert frame2.reader == "mdanalysis"
    # write_dump numbers atoms 1..n in file order: map back to the deck's IDs
    ids = d["id"].astype(int)[frame2.ids - 1]
    assert ag.partition(ids, labels2) == lammps
