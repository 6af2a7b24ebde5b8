"""analysis.density_deviation: the fluid's |rho/rho0 - 1| per frame, matched by id."""
import numpy as np
import pytest

from analysis import density_deviation as dd


def test_largest_and_rms_over_the_fluid_only():
    ids = np.array([1, 2, 3, 4, 5])
    types = np.array([1, 1, 2, 1, 3])           # fluid types 1 and 2; 3 a wall
    rho = np.array([1000.0, 1001.0, 999.0, 1000.0, 1500.0])
    big, rms = dd.frame_deviation(types, ids, ids, rho, (1, 2), 1000.0)
    assert big == pytest.approx(1e-3)           # the wall's 50% is not counted
    assert rms == pytest.approx(np.sqrt((0 + 1e-6 + 1e-6 + 0) / 4))


def test_rows_are_matched_by_id_not_by_order():
    ids_t = np.array([3, 1, 2])
    types = np.array([9, 1, 1])                 # id 3 is not fluid
    ids_r = np.array([1, 2, 3])
    rho = np.array([1000.0, 1002.0, 2000.0])    # id 3's density is far off
    big, _ = dd.frame_deviation(types, ids_t, ids_r, rho, (1,), 1000.0)
    assert big == pytest.approx(2e-3)


def test_frames_of_other_atoms_are_refused():
    with pytest.raises(ValueError, match="other atoms"):
        dd.frame_deviation(np.ones(3), np.array([1, 2, 3]), np.array([1, 2, 4]),
                           np.ones(3), (1,), 1.0)


def test_a_folder_without_a_run_record_names_the_fix(tmp_path, capsys):
    with pytest.raises(SystemExit, match="no run record"):
        dd.main([str(tmp_path)])


def made_up_run(folder, scene, speed=0.03, dev=2e-3, nframes=3):
    """Fluid on a lattice filling valve 1's lumen, moving at `speed` along x, its density
    rho0 (1 + dev) on one particle, rho0 elsewhere; one particle of each flexible section
    (their IDs), its density far off rho0."""
    lay, dx = scene.meta["layout"], scene.dx
    xs = np.arange(lay["X0"][0] + dx / 2, lay["X0"][0] + lay["Lv"], dx)
    ys = np.arange(-lay["ymax_lumen"] + dx / 2, lay["ymax_lumen"], dx)
    x, y = (a.ravel() for a in np.meshgrid(xs, ys))
    flex = [scene.bodies[f"{name}_up"]["ids"][0] for name in ("flex1", "flex2")]
    ids = np.r_[np.arange(len(x)) + 10 * scene.counts["total"], flex].astype(int)
    n = len(ids)
    types = np.r_[np.full(len(x), scene.types_of("fluid")[0]), [scene.types["flexible"]] * 2]
    x, y = np.r_[x, lay["XF"]], np.r_[y, [lay["ywall_out"]] * 2]
    rho0 = scene.value("rho0")
    rho = np.full(n, rho0)
    rho[7], rho[-2:] = rho0 * (1 + dev), 2 * rho0
    box = f"ITEM: BOX BOUNDS pp pp pp\n0 {lay['Lx']}\n{-lay['ybox']} {lay['ybox']}\n-1 1\n"
    with open(folder / "valve.dump", "w") as fa, open(folder / "valve_sph.dump", "w") as fb:
        for step in range(0, 1000 * nframes, 1000):
            head = f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n{box}"
            fa.write(head + "ITEM: ATOMS id type x y z vx vy vz\n")
            fa.writelines(f"{ids[k]} {types[k]} {x[k]:.9g} {y[k]:.9g} 0 {speed} 0 0\n"
                          for k in range(n))
            fb.write(head + "ITEM: ATOMS id d_rho\n")
            fb.writelines(f"{ids[k]} {rho[k]:.12g}\n" for k in range(n))
    (folder / "valve_run.txt").write_text(f"preset tiny\nseed 1\ngeom {scene.path('')}\n"
                                          f"dt 1e-5\nperiod 3\n")


def test_valve_compare_takes_the_field_speed_and_the_density_from_the_dumps(tmp_path):
    from bench import valve_compare
    from geometry.scene import ensure
    scene = ensure("tiny", seed=1, quiet=True)
    made_up_run(tmp_path, scene)
    rows = dd.run_series(str(tmp_path))
    assert [r["time"] for r in rows] == pytest.approx([0.0, 0.01, 0.02])
    from analysis.run_record import read_run_record
    got = valve_compare.dump_observables(str(tmp_path), read_run_record(str(tmp_path)))
    assert got["field_speed_max"] == pytest.approx(0.03, rel=1e-9)
    assert got["valve_particle_speed_max"] == pytest.approx(0.03, rel=1e-9)
    assert got["density_dev_max"] == pytest.approx(2e-3, rel=1e-9)    # the wall's is not counted
    assert got["density_rms_max"] < 2e-3 / 10


def test_a_missing_frame_is_refused(tmp_path):
    from geometry.scene import ensure
    made_up_run(tmp_path, ensure("tiny", seed=1, quiet=True))
    text = (tmp_path / "valve.dump").read_text()
    (tmp_path / "valve.dump").write_text(text[:text.rfind("ITEM: TIMESTEP")])
    with pytest.raises(ValueError, match="no frame of the same step"):
        dd.run_series(str(tmp_path))
