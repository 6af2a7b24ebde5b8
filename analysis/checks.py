"""What an analysis tool checks of its inputs against each other before it computes.

    rec, scene = run_inputs(out)          # a valve run folder, its record, its scene, checked
    folder_kind(out, "sweep")             # a sweep folder, or a UserError saying what it is
    dump_fits_scene(path, scene)          # the dump's atoms, types and box are the scene's
    within_run(t, times, "--t-report", path)

Each check raises analysis.cli.UserError with one line that names the file and the mismatch
(the tools' run_main prints it and exits 2): a folder of another kind than the tool reads, a
file with no data, a dump analysed against a scene it was not written from, a time outside
the run.
"""
import os

import numpy as np

from analysis import dumps
from analysis.cli import UserError
from analysis.run_record import RECORD, read_run_record, run_scene

# the folders the tools read, each told by the file that marks it
KINDS = {
    "run": ("valve_run.txt", "a valve run folder", "inputs/valve.in's -var out"),
    "sweep": ("sweep.json", "a sweep folder", "analysis.sweep's --out"),
    "scene": ("valve.json", "a scene folder", "geometry.valve's --out"),
}


def folder_kind(path, want):
    """Checks that path is a folder of kind `want` (a key of KINDS)."""
    marker, what, origin = KINDS[want]
    if not os.path.exists(path):
        raise UserError(f"{path}: no such folder; give {what} ({origin})")
    if not os.path.isdir(path):
        raise UserError(f"{path} is a file, not a folder; give {what} ({origin})")
    if os.path.isfile(os.path.join(path, marker)):
        return
    for kind, (mark, other, made) in KINDS.items():
        if kind != want and os.path.isfile(os.path.join(path, mark)):
            raise UserError(f"{path} is {other} (its {mark}: {made}), not {what} (with a "
                            f"{marker}: {origin})")
    raise UserError(f"{path} has no {marker}: it is not {what} ({origin})")


def nonempty_file(path, what):
    """Checks that path is a file with something in it."""
    if not os.path.isfile(path):
        raise UserError(f"{path}: no such file ({what})")
    if os.path.getsize(path) == 0:
        raise UserError(f"{path} is empty ({what}): the run stopped before writing it; "
                        f"see the run's log")


def first_frame(path):
    """(header, atoms) of the dump's first frame; a UserError when it has none."""
    nonempty_file(path, "a LAMMPS text dump")
    try:
        for header, atoms in dumps.iter_frames(path):
            return header, atoms
    except ValueError as exc:
        raise UserError(f"{path}: {exc}") from None
    raise UserError(f"{path} holds no frame (no 'ITEM: ATOMS'): not a LAMMPS text dump, or "
                    f"the run stopped before its first frame")


def scene_types(scene):
    """(ids, types) of the atoms of the scene's valve.data, sorted by ID."""
    path = scene.path("valve.data")
    with open(path) as fh:
        for line in fh:
            if line.startswith("Atoms"):
                break
        fh.readline()  # the blank line after the section's title
        data = np.loadtxt(fh, max_rows=scene.counts["total"], usecols=(0, 2), dtype=np.int64,
                          ndmin=2)
    order = np.argsort(data[:, 0])
    return data[order, 0], data[order, 1]


def dump_fits_scene(path, scene):
    """Checks that the dump's first frame has the scene's atoms: their number, the type of
    each atom ID (valve.data's), and the box length along x (the scene's period)."""
    header, atoms = first_frame(path)
    counts = scene.counts
    if header.natoms != counts["total"]:
        raise UserError(f"{path} has {header.natoms} atoms, the scene {scene.folder} "
                        f"{counts['total']}: the dump was not written from this scene (give "
                        f"the run's own scene)")
    if "id" in atoms and "type" in atoms:
        ids, types = scene_types(scene)
        order = np.argsort(atoms["id"])
        got_ids, got = atoms["id"][order].astype(np.int64), atoms["type"][order].astype(np.int64)
        if not np.array_equal(got_ids, ids):
            raise UserError(f"{path} has other atom IDs than {scene.path('valve.data')}: the "
                            f"dump was not written from this scene (give the run's own scene)")
        bad = np.flatnonzero(got != types)
        if bad.size:
            k = bad[0]
            raise UserError(f"{path}: {bad.size} atoms have another type than in "
                            f"{scene.path('valve.data')} (atom {ids[k]}: type {got[k]} in the "
                            f"dump, {types[k]} in the scene): the dump was not written from "
                            f"this scene (another seed's draw of the sticky particles?)")
    length = float(header.hi[0] - header.lo[0])
    if abs(length - scene.Lx) > 1e-6 * scene.Lx:
        raise UserError(f"{path}'s box is {length:.6g} m long in x, the scene {scene.folder}'s "
                        f"{scene.Lx:.6g} m: the dump was not written from this scene")


def run_inputs(out, dump=True):
    """(record, scene) of the valve run folder OUT, checked: a run folder, a record that
    names a scene folder that exists, and (dump) a valve.dump of that scene."""
    folder_kind(out, "run")
    rec = read_run_record(out)
    scene = run_scene(rec)
    if scene is None:
        raise UserError(f"{os.path.join(out, RECORD)} names the scene folder "
                        f"{rec.get('geom')!s}, which holds no scene (a relative path is taken "
                        f"from the folder the deck ran in: run the tool from there, or "
                        f"regenerate the scene with python3 -m geometry.valve)")
    if dump:
        dump_fits_scene(os.path.join(out, "valve.dump"), scene)
    return rec, scene


def within_run(t, times, what, path):
    """Checks that time t lies within the times of the run's file path (a sorted array)."""
    times = np.asarray(times, dtype=float)
    if times.size == 0:
        raise UserError(f"{path} has no rows")
    t0, t1 = float(times[0]), float(times[-1])
    slack = 1e-9 * max(abs(t1), 1.0)
    if not t0 - slack <= t <= t1 + slack:
        raise UserError(f"{what} {t:g} s lies outside {path}, which runs from {t0:g} to "
                        f"{t1:g} s: its value there would be the end frame's; give a time in "
                        f"that range")
