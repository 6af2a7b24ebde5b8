"""Unit tests of analysis/: analytic flows and validation metrics."""
import numpy as np
import pytest

from analysis import flows
from analysis.validate import relative_l2, tait_pressure, trajectory_difference
from analysis.dumps import read_dump

L, NU, F, V0 = 1e-3, 1e-6, 1e-4, 2.5e-5


def test_poiseuille_starts_at_rest_and_reaches_the_parabola():
    y = np.linspace(0, L, 41)
    assert np.max(np.abs(flows.poiseuille_startup(y, 0.0, L, NU, F))) < 1e-3 * F * L**2 / (8 * NU)
    steady = flows.poiseuille_startup(y, 50 * L**2 / NU, L, NU, F)
    np.testing.assert_allclose(steady, F / (2 * NU) * y * (L - y), atol=1e-12 * F * L**2 / NU)
    assert steady.max() == pytest.approx(F * L**2 / (8 * NU), rel=1e-9)


def test_poiseuille_series_solves_the_diffusion_equation():
    """du/dt = nu u'' + F, checked by finite differences at an interior point."""
    y = np.array([0.3 * L - 1e-6, 0.3 * L, 0.3 * L + 1e-6])
    t, dt = 0.1 * L**2 / NU, 1e-4
    u = flows.poiseuille_startup(y, t, L, NU, F)
    dudt = (flows.poiseuille_startup(y[1:2], t + dt, L, NU, F)
            - flows.poiseuille_startup(y[1:2], t - dt, L, NU, F)) / (2 * dt)
    uyy = (u[0] - 2 * u[1] + u[2]) / 1e-12
    assert dudt[0] == pytest.approx(NU * uyy + F, rel=1e-4)


def test_couette_limits():
    y = np.linspace(0, L, 41)
    np.testing.assert_allclose(flows.couette_startup(y, 50 * L**2 / NU, L, NU, V0), V0 * y / L,
                               atol=1e-12)
    early = flows.couette_startup(y[:-1], 1e-6 * L**2 / NU, L, NU, V0)
    assert np.max(np.abs(early[:30])) < 1e-3 * V0


def test_relative_l2_and_tait():
    assert relative_l2(np.array([1.0, 2.0]), np.array([1.0, 2.0])) == 0.0
    assert relative_l2(np.array([1.1, 2.2]), np.array([1.0, 2.0])) == pytest.approx(0.1)
    assert tait_pressure(1000.0, 1000.0, 10.0) == 0.0
    # dp/drho at rho0 is c0^2
    assert (tait_pressure(1000.001, 1000.0, 10.0) - tait_pressure(999.999, 1000.0, 10.0)) \
        / 0.002 == pytest.approx(100.0, rel=1e-6)


def _write_dump(path, ids, x, y, extra):
    with open(path, "w") as fh:
        fh.write("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n%d\n" % len(ids))
        fh.write("ITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n-0.5 0.5\n")
        names = " ".join(extra)
        fh.write(f"ITEM: ATOMS id type x y {names}\n")
        for k in range(len(ids)):
            vals = " ".join(repr(extra[n][k]) for n in extra)
            fh.write(f"{ids[k]} 1 {x[k]!r} {y[k]!r} {vals}\n")


def test_trajectory_difference_matches_atoms_by_lattice_cell(tmp_path):
    dx = 0.1
    cells = [(i, j) for i in range(3) for j in range(2)]
    x0 = np.array([(i + 0.5) * dx for i, _ in cells])
    y0 = np.array([(j + 0.5) * dx for _, j in cells])
    vx = np.arange(len(cells), dtype=float) + 1
    for name, ids in (("a", list(range(1, 7))), ("b", [4, 6, 1, 2, 5, 3])):
        _write_dump(tmp_path / f"{name}_lat.dump", ids, x0, y0, {})
        _write_dump(tmp_path / f"{name}.dump", ids, x0 + 0.01, y0,
                    {"vx": vx, "vy": 0 * vx, "d_rho": 1 + 0 * vx})
    a = (tmp_path / "a_lat.dump", tmp_path / "a.dump")
    b = (tmp_path / "b_lat.dump", tmp_path / "b.dump")
    assert max(trajectory_difference(a, b, dx).values()) == 0.0
    # one atom's velocity changed in b: found, relative to the largest |vx|
    d = read_dump(tmp_path / "b.dump")
    vx_b = d["vx"].copy()
    vx_b[0] += 0.6
    _write_dump(tmp_path / "b.dump", [4, 6, 1, 2, 5, 3], x0 + 0.01, y0,
                {"vx": vx_b, "vy": 0 * vx, "d_rho": 1 + 0 * vx})
    assert trajectory_difference(a, b, dx)["vx"] == pytest.approx(0.1)
