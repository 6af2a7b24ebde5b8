"""A valve scene folder, and the one way Python reads it.

    scene = load(scene_folder("tiny", 1))          # or load(any folder geometry.valve wrote)
    scene.types["sticky"], scene.types_of("fluid"), scene.dx, scene.near_leaflet
    scene.step(respa=4, cfl=0.1)["dt"]             # the deck's default step, to the last bit

A scene folder (`build/valve/PRESET-sSEED/` by default, the deck's and the generator's)
holds what geometry.valve writes: valve.data (read_data), valve.params.in (LAMMPS variables:
parameters, the scene contract, the time-step rules; inputs/valve.in includes it),
valve.json (all of it for Python: parameters, derived values, counts, the contract, the
rules, bodies, leaflet tips, near-leaflet polygons, the format) and valve.png (preview).
"""
import json
import os
import re
from dataclasses import dataclass

import numpy as np

from dmpvalve.paths import BUILD
from geometry import rules
from geometry.contract import DATA, FORMAT, JSON, PARAMS
SCENES = os.path.join(BUILD, "valve")


def scene_folder(preset, seed=1):
    """The default folder of a preset's scene: build/valve/PRESET-sSEED."""
    return os.path.join(SCENES, f"{preset}-s{seed}")


def regenerate_hint(folder, preset="PRESET", seed=1):
    return (f"/usr/bin/python3 -m geometry.valve --preset {preset} --seed {seed} "
            f"--out {folder}")


class SceneError(RuntimeError):
    """A scene folder that cannot be read; the message says how to make a good one."""


def read_params_in(path):
    """valve.params.in's `variable NAME STYLE VALUE` lines: {NAME: (STYLE, VALUE text)}."""
    out = {}
    with open(path) as fh:
        for line in fh:
            m = re.match(r'variable\s+(\w+)\s+(\w+)\s+("[^"]*"|\S+)', line)
            if m:
                out[m.group(1)] = (m.group(2), m.group(3).strip('"'))
    return out


@dataclass
class Scene:
    """A scene folder as loaded: its valve.json (`meta`) and valve.params.in (`variables`)."""
    folder: str
    meta: dict
    variables: dict

    def path(self, name):
        return os.path.join(self.folder, name)

    # --- what the scene is ------------------------------------------------------------
    @property
    def params(self):
        return self.meta["params"]

    @property
    def derived(self):
        return self.meta["derived"]

    @property
    def counts(self):
        return self.meta["counts"]

    @property
    def preset(self):
        return self.params["preset"]

    @property
    def seed(self):
        return self.params["seed"]

    @property
    def dx(self):
        return self.derived["dx"]

    @property
    def Lx(self):
        return self.derived["Lx"]

    @property
    def rstar(self):
        """r* of the sticky particles' 4-2 potential."""
        return self.derived["rstar"]

    @property
    def eps_scale(self):
        """Similarity scaling of eps from the paper's dx: eps_run = eps_paper eps_scale."""
        return self.derived["eps_scale"]

    @property
    def F_table1(self):
        """Table 1's contraction force per particle at this dx (N per metre)."""
        return self.derived["F_table1"]

    def contraction_force(self, F_calib):
        """The contraction force per wall particle at F_calib times Table 1's (N per metre,
        the deck's -var F): the one rule of the calibration (doc/valve.md, "Calibration of
        F"), of which the scene's own F_contract is the case F_calib = params["F_calib"]."""
        return F_calib * self.value("F_table1")

    def leaflet_damping(self, factor=1.0):
        """The leaflets' fix viscous damping (kg/s, the deck's -var gamma_leaf) at `factor`
        times the scene's, which keeps Table 1's damping per length."""
        return factor * self.value("gamma_leaf")

    @property
    def leaflets(self):
        return self.meta["leaflets"]

    @property
    def bodies(self):
        return self.meta["bodies"]

    @property
    def near_leaflet(self):
        """{valve name: (n, 2) array}: the near-leaflet polygons, absolute coordinates."""
        return {k: np.asarray(v, dtype=float) for k, v in self.meta["near_leaflet"].items()}

    # --- the contract -----------------------------------------------------------------
    @property
    def types(self):
        """{name: atom type}: fluid, sticky, fixed, flexible, leaflet, anchor."""
        return {n: t["id"] for n, t in self.meta["contract"]["types"].items()}

    @property
    def type_names(self):
        """{atom type: what it is}."""
        return {t["id"]: t["what"] for t in self.meta["contract"]["types"].values()}

    @property
    def groups(self):
        """{deck group: {style (type or molecule), ids, what}}."""
        return self.meta["contract"]["groups"]

    def types_of(self, name):
        """The atom types of a type set (sph, fluid, lsm, solids) or of a deck group defined
        by types (fluid, sticky, fixedwall, solid, moving_solid, ...), as a tuple."""
        c = self.meta["contract"]
        if name in c["type_sets"]:
            return tuple(c["type_sets"][name]["types"])
        if name in c["groups"] and c["groups"][name]["style"] == "type":
            return tuple(c["groups"][name]["ids"])
        raise KeyError(f"{name!r} names no type set or type group of the scene")

    @property
    def fluid_types(self):
        return self.types_of("fluid")

    @property
    def solid_types(self):
        """Every solid particle's type: the fixed wall and the LSM bodies."""
        return self.types_of("solids")

    # --- the rules --------------------------------------------------------------------
    def value(self, name):
        """A variable of valve.params.in as a number."""
        return float(self.variables[name][1])

    def step(self, respa, cfl, **override):
        """dt_sp (springs' step), dt_ac (acoustic limit) and dt (the deck's default step) at
        `respa` spring steps per step and acoustic factor `cfl`, with the scene's Kb_leaf,
        mass_solid, h and c0 unless `override` gives them (as -var would)."""
        values = {k: self.variables[k][1] for k in ("Kb_leaf", "mass_solid", "h", "c0")}
        values.update({k: v for k, v in override.items() if v is not None})
        return rules.steps(values, respa, cfl)


def load(folder):
    """The scene in `folder` (or the folder of a valve.json path); SceneError when there is
    none or it was written in another format."""
    folder = str(folder)
    if os.path.basename(folder) == JSON:
        folder = os.path.dirname(folder)
    js, pin = os.path.join(folder, JSON), os.path.join(folder, PARAMS)
    if not (os.path.isfile(js) and os.path.isfile(pin)):
        raise SceneError(f"no scene in {folder} (no {JSON} or {PARAMS}); generate one: "
                         f"{regenerate_hint(folder)}")
    with open(js) as fh:
        meta = json.load(fh)
    found = meta.get("format", 1)
    if found != FORMAT:
        p = meta.get("params", {})
        raise SceneError(f"{folder} holds a scene of format {found}, this checkout reads format "
                         f"{FORMAT}; regenerate it: rm -r {folder}, or "
                         f"{regenerate_hint(folder, p.get('preset', 'PRESET'), p.get('seed', 1))}")
    return Scene(folder=folder, meta=meta, variables=read_params_in(pin))


def generate(folder, preset="small", seed=1, dx=None, png=True, quiet=True, overrides=None):
    """Writes the scene of a preset (dx: another spacing; overrides: other values of its
    parameters, e.g. {"sticky_spacing": 2.0}) into `folder`, as `python3 -m geometry.valve`
    does; returns it loaded."""
    from geometry.build import build
    from geometry.params import default_params
    from geometry.writers import write_outputs
    p = default_params(preset)
    p["seed"] = seed
    if dx is not None:
        p["dx"] = dx
    p.update(overrides or {})
    write_outputs(build(p, quiet=quiet), str(folder), png=png, quiet=quiet)
    return load(folder)


def ensure(preset, seed=1, folder=None, dx=None, png=True, quiet=True, regenerate=None):
    """The scene in `folder` (default scene_folder(preset, seed)), generated first when it
    has no data file (what inputs/valve.in does on first use). A scene of another format is
    generated again where `regenerate` (default: for the default folder, whose files follow
    from preset and seed), else refused (SceneError)."""
    regenerate = folder is None if regenerate is None else regenerate
    folder = str(folder or scene_folder(preset, seed))
    why = "generating"
    if os.path.isfile(os.path.join(folder, DATA)):
        try:
            return load(folder)
        except SceneError:
            if not regenerate:
                raise
            why = "regenerating (its files were of another format)"
    if not quiet:
        print(f"[geometry] {why} the {preset} scene (seed {seed}) in {folder}", flush=True)
    return generate(folder, preset, seed, dx, png=png, quiet=quiet)
