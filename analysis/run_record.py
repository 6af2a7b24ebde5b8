"""The run record of a valve run, OUT/valve_run.txt, and the scene it names.

    rec = read_run_record(out)        # {"dt": 6.25e-06, "period": 3.0, "geom": ..., ...}
    scene = run_scene(rec)            # geometry.scene.Scene, or None
    run_period(rec, scene)            # the contraction period the run used
    scene_default("F_calib")          # what a run takes from its scene when not told

inputs/valve.in writes the record ("key value" lines: every physical parameter the run
used, its time step and its scene folder); every figure, benchmark and analysis of a valve
run reads it here rather than assuming the deck's defaults.
"""
import os

from dmpvalve.lmp import number_or_text
from geometry.params import default_params
from geometry.scene import SceneError
from geometry.scene import load as load_scene

RECORD = "valve_run.txt"


def read_run_record(out):
    """OUT/valve_run.txt as a dict (numbers as floats); {} when the run predates it."""
    path = os.path.join(out, RECORD)
    rec = {}
    if os.path.isfile(path):
        with open(path) as fh:
            for line in fh:
                k, _, v = line.strip().partition(" ")
                if k:
                    rec[k] = number_or_text(v)
    return rec


def run_scene(rec):
    """The run's scene (the record's geom folder, as the deck saw it from its working
    directory); None when the run has no record or the folder is gone."""
    geom = str(rec.get("geom", ""))
    try:
        return load_scene(geom) if geom else None
    except SceneError:
        return None


def scene_default(name, preset="small"):
    """A parameter a valve run takes from its scene unless told otherwise (period, F_calib,
    gamma_leaf, ...): the generator's value for the preset (geometry.params), which the
    scene's valve.params.in gives the deck and its valve.json gives Python."""
    return default_params(preset)[name]


def run_period(rec, scene=None):
    """The contraction period (s) a finished run used: its record's; for a run without one
    (an older deck), its scene's, else the generator's default."""
    if "period" in rec:
        return float(rec["period"])
    if scene is not None:
        return float(scene.params["period"])
    return float(scene_default("period"))
