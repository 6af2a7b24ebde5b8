"""analysis.leaflet_accumulation: the stays of a particle in a region (hand-counted runs of
frames), and one hand-built frame in the tiny scene's geometry: sticky particles inside a
near-leaflet polygon (two of them an agglomerate), one on a leaflet particle, one far from
both."""
import numpy as np
import pytest
from matplotlib.path import Path

from analysis.leaflet_accumulation import frame_measures, stays


def test_stays_are_the_runs_of_frames_each_cut_one_included():
    member = np.array([[1, 0, 1],
                       [1, 0, 0],
                       [0, 1, 1],
                       [1, 1, 1]], dtype=bool)
    # particle 0: 2 frames, then 1 (cut by the end); 1: 2 (cut); 2: 1, then 2 (cut)
    assert sorted(stays(member, 0.5).tolist()) == sorted([1.0, 0.5, 1.0, 0.5, 1.0])
    assert len(stays(np.zeros((3, 2), bool), 1.0)) == 0


def _inside_point(poly):
    """A point well inside the polygon: the vertex mean, nudged until it is inside."""
    path = Path(poly)
    c = poly.mean(axis=0)
    for f in np.linspace(0.0, 0.9, 10):
        p = c + f * (poly[0] - c)
        if path.contains_point(p):
            return p
    pytest.fail("no inside point found")


def test_one_frame_near_on_and_far(tiny_scene):
    sc = tiny_scene
    rstar = sc.rstar
    poly = next(iter(sc.near_leaflet.values()))
    p = _inside_point(poly)
    sticky, leaf = sc.types["sticky"], sc.types["leaflet"]
    # on the axis halfway between the valves: far from every leaflet and pocket
    mid = np.array([0.5 * (sc.value("xvalve1") + sc.value("xvalve2")), 0.0])
    xs = [p, p + [0.5 * rstar, 0.0],                   # an agglomerate of two, near
          mid,                                         # alone, far from everything
          mid + [10 * rstar, 0.0],                     # on a leaflet particle placed by it
          mid + [10 * rstar, 0.9 * rstar]]
    pos = np.array(xs)
    atoms = {"id": np.arange(1, 6), "type": np.array([sticky] * 4 + [leaf]),
             "x": pos[:, 0], "y": pos[:, 1]}
    bounds = np.array([[0.0, sc.Lx], [-0.02, 0.02], [-1e-3, 1e-3]])
    m, ids, near, on = frame_measures(atoms, bounds, sc)
    assert m["n_sticky"] == 4 and m["n_sticky_near"] == 2 and m["n_near"] == 1
    assert m["mean_near"] == 2.0
    assert m["n_sticky_on"] == 1 and m["n_on"] == 1 and m["mean_on"] == 1.0
    assert near.tolist() == [True, True, False, False]
    assert on.tolist() == [False, False, False, True]
