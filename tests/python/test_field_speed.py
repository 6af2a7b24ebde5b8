"""analysis.field_speed: the velocity field's largest speed against hand-built fields."""
import numpy as np
import pytest

from analysis import field_speed as fsp


def lattice(dx, lx, ly):
    x, y = np.meshgrid(np.arange(0.5, lx / dx) * dx, np.arange(-ly / dx / 2 + 0.5, ly / dx / 2) * dx)
    return x.ravel(), y.ravel()


def test_uniform_flow_gives_its_speed():
    x, y = lattice(4e-4, 0.02, 0.008)
    vx, vy = np.full_like(x, 0.03), np.full_like(x, -0.04)
    fs, ps, n = fsp.field_speed(x, y, vx, vy, 2e-3, 4e-4)
    assert fs == pytest.approx(0.05, rel=1e-12) and ps == pytest.approx(0.05, rel=1e-12)
    assert n == 10 * 4


def test_one_fast_particle_moves_the_field_by_its_share_only():
    dx, cell = 4e-4, 2e-3
    x, y = lattice(dx, 0.02, 0.008)
    vx, vy = np.zeros_like(x), np.zeros_like(x)
    vx[123] = 1.0
    fs, ps, _ = fsp.field_speed(x, y, vx, vy, cell, dx)
    assert ps == 1.0
    assert fs == pytest.approx(1.0 / (cell / dx) ** 2, rel=1e-12)   # 25 particles per cell


def test_poiseuille_field_speed_is_the_cell_mean_of_the_centre():
    dx, cell, half = 2e-4, 2e-3, 4e-3
    x, y = lattice(dx, 0.02, 2 * half)
    u = 0.04 * (1 - (y / half) ** 2)
    fs, ps, _ = fsp.field_speed(x, y, u, 0 * u, cell, dx)
    # the cells next to the axis average u over |y| < cell: 0.04 (1 - (cell/half)^2/3)
    assert fs == pytest.approx(0.04 * (1 - (cell / half) ** 2 / 3), rel=2e-3)
    assert ps == pytest.approx(u.max())
    assert fs < ps


def test_half_empty_cells_are_left_out():
    dx, cell = 4e-4, 2e-3
    x, y = lattice(dx, 0.02, 0.008)
    vx = np.zeros_like(x)
    lone = np.array([0.031]), np.array([0.0071])     # one particle in a cell of its own
    fs, _, _ = fsp.field_speed(np.r_[x, lone[0]], np.r_[y, lone[1]], np.r_[vx, 5.0],
                               np.r_[vx, 0.0], cell, dx)
    assert fs == 0.0


def test_valve_mask_keeps_the_valve_regions_lumen():
    lay = {"Lx": 0.18, "X0": [0.0, 0.09], "Lv": 0.04, "ymax_lumen": 0.005}
    x = np.array([0.01, 0.05, 0.095, 0.135, 0.01, 0.19])
    y = np.array([0.0, 0.0, 0.004, 0.0, 0.006, 0.0])
    assert fsp.valve_mask(x, y, lay).tolist() == [True, False, True, False, False, True]


def test_no_full_cell_is_an_error_naming_the_cell():
    x, y = lattice(4e-4, 0.004, 0.004)
    with pytest.raises(ValueError, match="give a larger --cell"):
        fsp.field_speed(x[:3], y[:3], x[:3] * 0, y[:3] * 0, 2e-3, 4e-4)
