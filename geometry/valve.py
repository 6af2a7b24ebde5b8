"""Two-valve periodic vein of Baksamawi et al. (2021): the scene generator's command line.

    /usr/bin/python3 -m geometry.valve --preset small [--seed 1] [--out build/valve/small-s1]
        [--dx DX] [--D 8.7e-3] [--leaflet-length 17.5e-3] ... [--set NAME=VALUE] [--no-data]

writes the scene folder (default build/valve/PRESET-sSEED, where inputs/valve.in looks):
valve.data (read_data file, atom_style bond, with a `dmp_sph_state` section),
valve.params.in (LAMMPS variables: parameters, the scene contract, the time-step rules),
valve.json (everything, for geometry.scene.load()) and valve.png (preview). The scene, its
parameters and their sources are described in geometry/README.md.

Scene, in metres (SI, 2D: masses, forces, energies per metre of depth): x along the vein,
periodic with period Lx; y across, axis at y = 0. Along x:

    [valve region 1: fixed wall + sinus + 2 leaflets][flexible section 1]
    [valve region 2: fixed wall + sinus + 2 leaflets][flexible section 2] -> periodic

Every length is physical (the same for every preset); only dx changes. Solids are built
on their own square lattices so that every spring starts exactly at its rest length.

The generator's parts: geometry.params (presets, defaults, checks, layout), geometry.shapes
(walls, leaflets, lattices, regions), geometry.build (the scene in memory, derived values),
geometry.contract (types, bonds, molecules, groups), geometry.rules (scalings, time step),
geometry.writers and geometry.preview (the files), geometry.scene (the folder and its
loader).
"""
import argparse
import sys
import time

from geometry.build import build
from geometry.params import (PHYSICS_DEFAULTS, PRESETS, SCENE_DEFAULTS, SHAPE_DEFAULTS,
                             GeometryError, default_params)
from geometry.scene import scene_folder
from geometry.writers import write_outputs

OVERRIDES = list(SHAPE_DEFAULTS) + list(SCENE_DEFAULTS)
HELP = {
    "D": "lumen diameter between the inner wall layers at dx_ref; kept between surfaces (m)",
    "valve_length": "x length of each fixed-wall valve region (m)",
    "flex_length": "x length of each flexible section (m)",
    "anchor_offset": "valve region start -> leaflet base and sinus start (m)",
    "leaflet_length": "leaflet base -> tip along its lumen-side layer (m)",
    "tip_gap": "distance between the two lumen-side tips of a valve at dx_ref; kept between surfaces (m)",
    "sinus_length": "x length of the sinus bulge (m)",
    "sinus_depth": "outward bulge of each wall at the sinus centre (m)",
    "near_band": "width of the near-leaflet band of the analysis region (m)",
    "ymargin": "box margin in y beyond the outer wall layer (m)",
    "sticky_fraction": "fraction of the fluid particles made sticky, in [0, 1)",
    "sticky_spacing": "the sticky particles start at least this many dx apart: 3 (beyond the "
                      "4-2 reach), 2 (inside it) or 0 (plain random)",
    "fluid_clearance": "fluid removed closer than this many dx to a solid",
    "fsi_reach": "the fluid-solid repulsion ends at this many dx (below fluid_clearance)",
}


def parse_args(argv):
    ap = argparse.ArgumentParser(
        prog="geometry.valve",
        description="Two-valve periodic vein of Baksamawi et al. (2021): writes valve.data, "
                    "valve.params.in, valve.json and valve.png into --out. Lengths in metres; give "
                    "negative values as --name=-1e-3.")
    ap.add_argument("--preset", choices=list(PRESETS), default="small",
                    help="paper (dx 1e-4 m, Table 1 counts, ~169k particles), medium (dx 2e-4, "
                         "~44k), small (dx 4e-4, ~12k), tiny (dx 8e-4, ~3.6k, for tests); "
                         "default small")
    ap.add_argument("--out", default=None,
                    help="output folder (default build/valve/PRESET-sSEED, the deck's)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the sticky-particle draw")
    ap.add_argument("--dx", type=float, default=None, help="particle spacing (overrides the preset)")
    for name in OVERRIDES:
        ap.add_argument("--" + name.replace("_", "-"), dest=name, type=float, default=None,
                        help=f"{HELP[name]}; default {({**SHAPE_DEFAULTS, **SCENE_DEFAULTS})[name]:g}")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="physics parameter: " + ", ".join(PHYSICS_DEFAULTS))
    ap.add_argument("--no-data", action="store_true",
                    help="count only: write valve.params.in and valve.json, no data file, no png")
    ap.add_argument("--no-png", action="store_true", help="skip the preview")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    return ap.parse_args(argv)


def params_from_args(args):
    p = default_params(args.preset)
    p["seed"] = args.seed
    if args.dx is not None:
        p["dx"] = args.dx
    for name in OVERRIDES:
        v = getattr(args, name)
        if v is not None:
            p[name] = v
    for item in args.set:
        name, _, val = item.partition("=")
        if name not in PHYSICS_DEFAULTS or not val:
            raise GeometryError("--set", item, "not NAME=VALUE with a physics parameter",
                                f"use one of {', '.join(PHYSICS_DEFAULTS)}")
        try:
            p[name] = float(val)
        except ValueError:
            raise GeometryError(name, val, "not a number", "give a number") from None
    return p


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    t0 = time.time()
    try:
        p = params_from_args(args)
        sc = build(p, quiet=args.quiet)
    except GeometryError as e:
        print(f"geometry.valve: error: {e}", file=sys.stderr)
        return 2
    out = args.out or scene_folder(args.preset, args.seed)
    files = write_outputs(sc, out, data=not args.no_data, png=not (args.no_data or args.no_png),
                          quiet=args.quiet)
    c = sc.counts()
    if not args.quiet:
        print(f"geometry.valve: {c['total']} particles (fluid {c['fluid']}, sticky {c['sticky']}, "
              f"fixed {c['fixed']}, flexible {c['flexible']}, leaflets {c['leaflet']}, "
              f"anchored {c['anchor']}), {c['bonds']} bonds; {len(files)} files in {out} "
              f"({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
