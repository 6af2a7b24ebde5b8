"""analysis.fluid_pairs on a frame built by hand: a wall of solid particles 1 dx apart along
y = 0, two fluid particles merged in the pocket between two of them (both at the repulsion's
reach), one merged pair away from the wall, a lone particle against the wall, and the rest
of the fluid on a lattice. Periodic in x: a pair across the seam counts."""
import numpy as np

from analysis.fluid_pairs import frame_pairs

DX, REACH, LX = 1e-4, 0.85, 2e-3


def _frame():
    xs, ys, ts = [], [], []
    for k in range(20):                                   # the wall, type 3
        xs.append((k + 0.5) * DX); ys.append(0.0); ts.append(3)
    depth = np.sqrt(REACH ** 2 - 0.25) * DX               # the pocket between x = 5.5 and 6.5 dx
    for dxk in (0.0, 0.01 * DX):                          # merged in the pocket
        xs.append(6 * DX + dxk); ys.append(depth); ts.append(1)
    xs.append(12.5 * DX); ys.append(REACH * DX); ts.append(1)   # alone, on top of a solid
    for dxk in (0.0, 0.05 * DX):                          # merged across the seam, off the wall
        xs.append(np.mod(LX - 0.02 * DX + dxk, LX)); ys.append(5 * DX); ts.append(2)
    for i in range(20):                                   # lattice fluid, 1 dx apart
        for j in range(8, 12):
            xs.append((i + 0.5) * DX); ys.append(j * DX); ts.append(1)
    atoms = {"x": np.array(xs), "y": np.array(ys), "type": np.array(ts)}
    bounds = np.array([[0.0, LX], [-1e-3, 2e-3], [-1e-4, 1e-4]])
    return atoms, bounds


def test_pairs_pockets_and_the_seam_are_counted():
    atoms, bounds = _frame()
    n = frame_pairs(atoms, bounds, DX, (1, 2), (3,), below=0.1, reach=REACH)
    assert n["pairs"] == 2 and n["paired"] == 4
    assert n["closest_dx"] < 0.02
    # the pocket pair has both nearest solids at the reach; the lone particle one only
    assert n["paired_in_pocket"] == 2 and n["paired_at_reach"] == 2
    assert n["fluid_in_pocket"] == 2
    assert n["fluid"] == 2 + 1 + 2 + 80


def test_a_lattice_has_no_pairs():
    atoms, bounds = _frame()
    keep = np.arange(len(atoms["x"])) >= 25               # the wall's 20, the 5 placed ones
    keep[:20] = True
    lattice = {k: v[keep] for k, v in atoms.items()}
    n = frame_pairs(lattice, bounds, DX, (1, 2), (3,), below=0.1, reach=REACH)
    assert n["pairs"] == 0 and abs(n["closest_dx"] - 1.0) < 1e-9 and n["fluid_in_pocket"] == 0
