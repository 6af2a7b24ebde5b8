"""What a sweep keeps of each finished run: the small outputs its report needs, in a folder
that is committed (bench/results/sweep/), so that the report is redone and the sweep resumed
on a machine that never held the runs.

    /usr/bin/python3 -m analysis.sweep_keep SWEEP KEEP

For every finished run of the sweep folder SWEEP (its done.json), KEEP/<run folder>/ gets

* ``done.json``, ``valve_run.txt``: the run's parameters, summary line and run record, their
  folders written relative to the checkout the run came from (``build/valve/small-s1``) and
  to its sweep folder (``SWEEP/eps_1e-06``): no machine's folder is committed;
* ``valve_thermo.txt``: the flow series (backflow per cycle, gaps, speeds; analysis.valve_cycles);
* ``valve_agglomerates.csv``, ``valve_sizes_all.csv``: the agglomerate series, near and away
  from the leaflets, and the size distribution of every frame (Figs. 4, 5, 6);
* ``valve_frames.csv``: the field speed and the sections' displacement per frame;
* ``valve_leaflets.csv``, ``valve_leaflets.json``: sticky particles and agglomerates near and
  on the leaflets per frame, and their summaries (with residence times) over the last cycle
  and over the run (analysis.leaflet_accumulation; bench.eps_wall_contrast reads them);
* ``valve_density.csv``: the fluid's largest and RMS |rho/rho0 - 1| per frame
  (analysis.density_deviation);
* ``figure_frames.npz``: the three frames the figures draw (the middle of each section's last
  contraction, Fig. 3; the last frame, Fig. 6), positions and velocities in float32.

The dumps (about 100 MB a run at ``small``) stay in SWEEP. KEEP/sweep.json is SWEEP's index
with the scene named by preset and seed, not by a machine's folder. A run is copied with
its done.json last, so a kept folder with a done.json is whole; analysis.sweep (``--keep``)
counts such a run as finished and does not run it again.
"""
import argparse
import os
import sys

import numpy as np

from analysis import density_deviation, leaflet_accumulation, valve_cycles, valve_plots
from analysis.cli import UserError, run_main, write_rows
from analysis.dumps import read_frames
from analysis.run_record import read_run_record
from analysis.valve_job import copy_atomic, read_json, write_json_atomic
from dmpvalve.paths import ROOT
from geometry import scene as scenes

# copied as they are (valve_run.txt and done.json with portable folders); done.json last:
# it marks the kept run whole
FILES = ("valve_thermo.txt", "valve_agglomerates.csv", "valve_sizes_all.csv")
# what decides whether a kept run is the run it was kept from (the command may differ in its
# folders only)
SAME = ("params", "wall_s", "summary")
FIGURE_FRAMES = "figure_frames.npz"
COLUMNS = {"id": np.int32, "type": np.int8, "x": np.float32, "y": np.float32,
           "vx": np.float32, "vy": np.float32}


def pick_figure_frames(folder):
    """[(label, frame)] of the run's dump: Fig. 3's two phase frames, then the last frame."""
    frames = read_frames(os.path.join(folder, "valve.dump"))
    picks = valve_plots.phase_frames(valve_plots.read_series(folder), frames)
    return picks + [("last frame", frames[-1])]


def save_figure_frames(path, picks):
    """The picked frames in one compressed npz (written under a temporary name, then moved)."""
    arrays = {"labels": np.array([label for label, _ in picks])}
    for k, (_, (step, bounds, d)) in enumerate(picks):
        arrays[f"f{k}_step"] = np.array(step)
        arrays[f"f{k}_bounds"] = np.asarray(bounds, dtype=float)
        for col, kind in COLUMNS.items():
            arrays[f"f{k}_{col}"] = np.asarray(d[col]).astype(kind)
    tmp = path + ".part.npz"
    np.savez_compressed(tmp, **arrays)
    os.replace(tmp, path)


def load_figure_frames(path):
    """[(label, (step, bounds, columns))] as saved by save_figure_frames; the columns as
    float64 arrays like analysis.dumps gives them."""
    with np.load(path) as z:
        labels = [str(s) for s in z["labels"]]
        out = []
        for k, label in enumerate(labels):
            cols = {c: z[f"f{k}_{c}"].astype(float) for c in COLUMNS}
            out.append((label, (int(z[f"f{k}_step"]), z[f"f{k}_bounds"], cols)))
    return out


def figure_frames(folder):
    """(Fig. 3's picks, the last frame) of a run folder or a kept one."""
    saved = os.path.join(folder, FIGURE_FRAMES)
    if os.path.isfile(os.path.join(folder, "valve.dump")):
        picks = pick_figure_frames(folder)
    elif os.path.isfile(saved):
        picks = load_figure_frames(saved)
    else:
        raise UserError(f"{folder}: neither valve.dump nor {FIGURE_FRAMES}; keep the run again "
                        f"from its sweep folder (python3 -m analysis.sweep_keep)")
    return picks[:-1], picks[-1][1]


def portable(text, anchors):
    """text with an absolute folder under one of anchors [(folder, name)] written as name/rest
    (name "." for the checkout: a path relative to it); other text as it is."""
    if not os.path.isabs(text):
        return text
    for base, name in anchors:
        base = os.path.normpath(base)
        if text == base or text.startswith(base + os.sep):
            rest = os.path.relpath(text, base)
            return rest if name == "." else os.path.normpath(os.path.join(name, rest))
    return text


def run_anchors(folder, done):
    """The folders a run's files name: its sweep folder (SWEEP) and the checkout it ran from
    (the deck's dmp_root, from the command)."""
    cmd = done.get("command", [])
    anchors = [(os.path.dirname(os.path.abspath(folder)), "SWEEP")]
    for k in range(len(cmd) - 2):
        if cmd[k] == "-var" and cmd[k + 1] == "dmp_root":
            anchors.insert(0, (cmd[k + 2], "."))
    return anchors


def portable_done(done, anchors):
    return dict(done, command=[portable(t, anchors) for t in done.get("command", [])])


def write_portable_record(src, dst, anchors):
    """valve_run.txt with each absolute folder (geom) made portable."""
    lines = []
    with open(src) as fh:
        for line in fh:
            key, sep, value = line.rstrip("\n").partition(" ")
            lines.append(f"{key}{sep}{portable(value, anchors)}\n")
    tmp = dst + ".tmp"
    with open(tmp, "w") as fh:
        fh.writelines(lines)
    os.replace(tmp, dst)


def same_run(a, b):
    return all(a.get(k) == b.get(k) for k in SAME)


def keep_run(folder, dest, scene, dt):
    """Copies one finished run's small outputs from folder to dest (done.json last)."""
    os.makedirs(dest, exist_ok=True)
    done = read_json(os.path.join(folder, "done.json"))
    anchors = run_anchors(folder, done)
    write_portable_record(os.path.join(folder, "valve_run.txt"),
                          os.path.join(dest, "valve_run.txt"), anchors)
    for name in FILES:
        copy_atomic(os.path.join(folder, name), os.path.join(dest, name))
    # the per-frame series: from the dumps, saved beside them as analysis.valve_cycles does
    valve_cycles.frames(folder, scene, dt)
    copy_atomic(os.path.join(folder, valve_cycles.FRAMES), os.path.join(dest, valve_cycles.FRAMES))
    save_figure_frames(os.path.join(dest, FIGURE_FRAMES), pick_figure_frames(folder))
    density_deviation.write_csv(density_deviation.run_series(folder),
                                os.path.join(dest, "valve_density.csv"))
    rows, summaries = leaflet_accumulation.run_summaries(folder)
    write_rows(os.path.join(dest, "valve_leaflets.csv"), rows)
    write_json_atomic(os.path.join(dest, leaflet_accumulation.SUMMARIES),
                      {w: dict(s, run=os.path.basename(folder)) for w, s in summaries.items()})
    write_json_atomic(os.path.join(dest, "done.json"), portable_done(done, anchors))


def default_geom(index):
    """The default scene folder of the index's preset and seed, relative to the repository
    (build/valve/PRESET-sSEED), when geom is such a folder (of any checkout); else geom."""
    geom, preset, seed = index.get("geom"), index.get("preset"), index.get("seed", 1)
    name = f"{preset}-s{seed}"
    if preset and (geom is None or (
            os.path.basename(os.path.normpath(geom)) == name and
            os.path.basename(os.path.dirname(os.path.normpath(geom))) == "valve")):
        return os.path.relpath(scenes.scene_folder(preset, seed), ROOT)
    return geom


def sweep_scene(index):
    """The sweep's scene: its geom folder (relative ones from the repository root); where
    that is gone and it was the default scene of the sweep's preset and seed (a kept sweep on
    a fresh clone), that scene, generated as inputs/valve.in would."""
    geom = default_geom(index)
    path = geom if os.path.isabs(geom) else os.path.join(ROOT, geom)
    if os.path.isfile(os.path.join(path, "valve.json")):
        return scenes.load(path)
    if os.path.isabs(geom):
        raise UserError(f"the sweep's scene {geom} is gone and is not the default scene of "
                        f"preset {index['preset']}, seed {index['seed']}: generate it again "
                        f"({scenes.regenerate_hint(geom, index['preset'], index['seed'])})")
    return scenes.ensure(index["preset"], int(index.get("seed", 1)), quiet=True)


def kept_index(index):
    """SWEEP's index for KEEP: a default scene named relative to the repository (no
    machine's folder), the runs' folders as they are."""
    return dict(index, geom=default_geom(index))


def kept_wall(keep):
    """The wall time KEEP/sweep.json holds (0 where there is none yet)."""
    path = os.path.join(keep, "sweep.json")
    return read_json(path).get("wall_total_s", 0.0) if os.path.isfile(path) else 0.0


# what makes two indexes one sweep (np and jobs may differ between its jobs)
SAME_SWEEP = ("preset", "seed", "time", "period", "eps_scale", "vars", "step")
# the -var options of the fluid's step: runs and sweeps are told apart by the step they took
# (the "step" entry: density rule and cfl), not by whether it was given or the deck's default,
# so that a run of the default before a change of the default is not taken for one after it
STEP_VARS = ("density", "cfl")


def recorded_step(folder):
    """{density, cfl} a finished run took, from its valve_run.txt (cfl None where a dt was
    given); None where the folder holds no record."""
    rec = read_run_record(folder)
    if "density" not in rec:
        return None
    cfl = rec.get("cfl", "none")
    return {"density": rec["density"], "cfl": None if cfl == "none" else float(cfl)}


def with_step(params, folder=None):
    """params (a run's, or a sweep index) as compared: the vars without those of the step,
    and the step, its own or (written before there was one) the record's in folder."""
    out = dict(params, vars={k: v for k, v in params.get("vars", {}).items()
                             if k not in STEP_VARS})
    if "step" not in out and folder is not None:
        out["step"] = recorded_step(folder)
    return out


def merged_runs(keep_path, index):
    """The runs KEEP/sweep.json lists already and SWEEP's, one per folder, in eps order: a
    sweep of some of the eps (the contrast's eps_wall = 0 side, a second job) adds to the
    kept index and never drops the runs it did not run. Refuses an index of another sweep."""
    old = read_json(keep_path) if os.path.isfile(keep_path) else {"runs": []}
    if old["runs"]:
        keep = os.path.dirname(keep_path)
        old = with_step(old, os.path.join(keep, old["runs"][0]["folder"]))
        new = with_step(index)
        differ = [k for k in SAME_SWEEP if k in old and k in new and old[k] != new[k]]
        if differ:
            k = differ[0]
            raise UserError(f"{keep_path} is of another sweep ({k} {old.get(k)!r} there, "
                            f"{new.get(k)!r} here): give this sweep a kept folder of its own")
    runs = {r["folder"]: r for r in old["runs"]}
    runs.update({r["folder"]: r for r in index["runs"]})
    return sorted(runs.values(), key=lambda r: r["eps"])


def write_kept_index(keep, index, wall_total_s):
    """KEEP/sweep.json: SWEEP's index (kept_index) with the runs KEEP held already and the
    wall time of the kept runs."""
    os.makedirs(keep, exist_ok=True)
    path = os.path.join(keep, "sweep.json")
    write_json_atomic(path, dict(kept_index(index), runs=merged_runs(path, index),
                                 wall_total_s=wall_total_s))


def keep_sweep(sweep, keep, scene, quiet=False):
    """Keeps every finished run of the sweep folder that KEEP does not hold yet; returns the
    number copied."""
    index = read_json(os.path.join(sweep, "sweep.json"))
    n = 0
    for r in index["runs"]:
        src, dest = os.path.join(sweep, r["folder"]), os.path.join(keep, r["folder"])
        done_path, kept_path = os.path.join(src, "done.json"), os.path.join(dest, "done.json")
        if not os.path.isfile(done_path):
            continue
        done = read_json(done_path)
        if os.path.isfile(kept_path) and same_run(read_json(kept_path), done):
            continue
        if not quiet:
            print(f"[sweep_keep] {src} -> {dest}", flush=True)
        keep_run(src, dest, scene, float(done["summary"]["dt"]))
        n += 1
    # the kept folder may hold the wall time of earlier jobs, of other sweep folders
    write_kept_index(keep, index, max(index.get("wall_total_s", 0.0), kept_wall(keep)))
    return n


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m analysis.sweep_keep",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("sweep", help="sweep folder (analysis.sweep --out)")
    ap.add_argument("keep", help="folder of the kept outputs (bench/results/sweep/...)")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    if not os.path.isfile(os.path.join(a.sweep, "sweep.json")):
        raise UserError(f"{a.sweep} has no sweep.json: not a sweep folder (analysis.sweep --out)")
    if os.path.realpath(a.sweep) == os.path.realpath(a.keep):
        raise UserError(f"the kept folder {a.keep} is the sweep folder itself: give another")
    scene = sweep_scene(read_json(os.path.join(a.sweep, "sweep.json")))
    n = keep_sweep(a.sweep, a.keep, scene, a.quiet)
    if not a.quiet:
        print(f"[sweep_keep] {n} run(s) kept in {a.keep}")
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main, "analysis.sweep_keep"))
