"""The fluid's density deviation from rho0, per dumped frame of a valve run.

    /usr/bin/python3 -m analysis.density_deviation RUN [--csv RUN/valve_density.csv]

Weakly compressible SPH keeps |rho/rho0 - 1| near Ma^2 (about 1e-5 at the valve's 0.04 m/s
and c0 = 10 m/s); a time step, an integrator or a stabiliser that lets it grow is changing the
fluid, whatever the flow looks like. Per frame of valve_sph.dump (id d_rho), joined by id with
valve.dump's types, over the fluid particles: the largest and the RMS deviation. The fixed
walls' densities are left out (their SPH density is the fluid's, mirrored).

Writes RUN/valve_density.csv (time, largest, RMS) and prints the largest of each over the run.
"""
import argparse
import os
import sys

import numpy as np

from analysis.dumps import iter_frames
from analysis.run_record import read_run_record, run_scene


def frame_deviation(types, ids_typed, ids_rho, rho, fluid_types, rho0):
    """(largest, RMS) of |rho/rho0 - 1| over the fluid of one frame; the two dumps' rows are
    matched by id (both are sorted by id, but a frame of another length is refused)."""
    order_t, order_r = np.argsort(ids_typed), np.argsort(ids_rho)
    if len(ids_typed) != len(ids_rho) or not np.array_equal(ids_typed[order_t],
                                                            ids_rho[order_r]):
        raise ValueError("valve.dump and valve_sph.dump hold other atoms in a frame")
    fluid = np.isin(types[order_t].astype(int), fluid_types)
    dev = np.abs(rho[order_r][fluid] / rho0 - 1.0)
    if dev.size == 0:
        raise ValueError("no fluid particle in a frame")
    return float(dev.max()), float(np.sqrt(np.mean(dev ** 2)))


def run_series(out):
    """Rows (dicts: time, largest, rms) of a finished valve run."""
    rec = read_run_record(out)
    scene = run_scene(rec)
    if scene is None or "dt" not in rec:
        raise ValueError(f"{out}: no run record (valve_run.txt) naming a scene folder that "
                         f"exists: run inputs/valve.in with -var out {out}")
    dt, rho0 = float(rec["dt"]), float(scene.value("rho0"))
    fluid_types = scene.types_of("fluid")
    rows = []
    frames = iter_frames(os.path.join(out, "valve.dump"))
    for h_rho, a_rho in iter_frames(os.path.join(out, "valve_sph.dump")):
        h_t, a_t = next(frames, (None, None))
        if h_t is None or h_t.step != h_rho.step:
            raise ValueError(f"{out}: valve_sph.dump's frame of step {h_rho.step} has no "
                             f"frame of the same step in valve.dump")
        big, rms = frame_deviation(a_t["type"], a_t["id"], a_rho["id"], a_rho["d_rho"],
                                   fluid_types, rho0)
        rows.append({"time": h_rho.step * dt, "largest": big, "rms": rms})
    if not rows:
        raise ValueError(f"{out}: valve_sph.dump holds no frame")
    return rows


def write_csv(rows, path):
    with open(path, "w") as fh:
        fh.write("time,largest,rms\n")
        fh.writelines(f"{r['time']:.6g},{r['largest']:.6e},{r['rms']:.6e}\n" for r in rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="a valve run's output folder (valve.dump, valve_sph.dump)")
    ap.add_argument("--csv", help="output CSV [RUN/valve_density.csv]")
    a = ap.parse_args(argv)
    try:
        rows = run_series(a.run)
    except (ValueError, OSError) as e:
        sys.exit(f"analysis.density_deviation: {e}")
    write_csv(rows, a.csv or os.path.join(a.run, "valve_density.csv"))
    print(f"largest |rho/rho0 - 1| {max(r['largest'] for r in rows):.4g}, largest RMS "
          f"{max(r['rms'] for r in rows):.4g} ({len(rows)} frames)")


if __name__ == "__main__":
    main()
