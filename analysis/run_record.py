"""The run record of a valve run, OUT/valve_run.txt, and the scene it names.

    rec = read_run_record(out)        # {"dt": 6.25e-06, "period": 3.0, "geom": ..., ...}
    scene = run_scene(rec)            # geometry.scene.Scene, or None

inputs/valve.in writes the record ("key value" lines: every physical parameter the run
used, its time step and its scene folder); every figure, benchmark and analysis of a valve
run reads it here rather than assuming the deck's defaults.
"""
import os

from dmpvalve.lmp import number_or_text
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
