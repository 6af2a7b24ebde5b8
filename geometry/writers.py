"""The scene folder's files: valve.data (read_data, atom_style bond, with the SPH state),
valve.params.in (LAMMPS variables: parameters, the contract, the time-step rules) and
valve.json (everything, for geometry.scene.load()); the preview is geometry.preview."""
import json
import os
import textwrap

import numpy as np

from geometry import contract, rules
from geometry.build import derived
from geometry.contract import BOND_NAMES, DATA, JSON, MOL_LEAF, PARAMS, PNG, TYPE_NAMES
from geometry.params import PRESETS, TABLE1, progress

PARAM_VARS = [
    ("dx", "equal", "initial particle spacing (m)"),
    ("h", "index", "SPH kernel support radius h = 2.5 dx (m)"),
    ("rho0", "equal", "reference density (kg/m^3)"),
    ("c0", "index", "virtual sound speed (m/s)"),
    ("mu", "index", "dynamic viscosity (Pa s)"),
    ("mass", "equal", "mass of a fluid and fixed-wall particle: rho0 dx^2 (kg per metre of depth)"),
    ("mass_solid", "equal", "mass of an LSM particle: 2e-5 kg * dx/dx_ref, Table 1's mass per length (kg per metre)"),
    ("rho_solid", "equal", "SPH-state density of an LSM particle: mass_solid/dx^2 (kg/m^3)"),
    ("rstar", "index", "r* of the 12-6 wall repulsion = dx (m)"),
    ("Krep", "index", "12-6 repulsion constant: 1e-4 J * (dx/1e-4)^2 (J per metre)"),
    ("Kb_flex", "index", "flexible wall bond K, E = K (r-r0)^2: 1e5 * Kb_flex_scale, the paper's bending stiffness (J/m^2 per m)"),
    ("Kb_leaf", "index", "leaflet bond K, E = K (r-r0)^2: 5e6 * Kb_leaf_scale, the paper's bending stiffness (J/m^2 per m)"),
    ("gamma_flex", "index", "fix viscous damping of the flexible wall: 1 kg/s * dx/dx_ref (kg/s)"),
    ("gamma_leaf", "index", "fix viscous damping of the leaflets: 0.1 kg/s * dx/dx_ref (kg/s)"),
    ("gamma_bond_flex", "index", "dashpot of each flexible-wall spring (bond_style dmp/spring): 1 kg/s * Kb_flex_scale (kg/s)"),
    ("gamma_bond_leaf", "index", "dashpot of each leaflet spring (bond_style dmp/spring): 0.1 kg/s * Kb_leaf_scale (kg/s)"),
    ("F_contract", "index", "contraction force per particle: F_calib * 0.008 N * dx/1e-4 (N per metre)"),
    ("period", "index", "contraction cycle (s): section 1 first half, section 2 second"),
    ("yaxis", "equal", "y of the channel axis (m)"),
    ("Lx", "equal", "period of the scene in x = box length (m)"),
    ("D", "equal", "lumen diameter between the inner wall layers (m)"),
    ("xvalve1", "equal", "x of the tips of valve 1 (m)"),
    ("xvalve2", "equal", "x of the tips of valve 2 (m)"),
    ("xflow", "equal", "x of the flow-rate cross-section, middle of flexible section 1 (m)"),
    ("tip_v1_up", "equal", "atom ID, lumen-side tip of valve 1 upper leaflet (mol 11)"),
    ("tip_v1_lo", "equal", "atom ID, lumen-side tip of valve 1 lower leaflet (mol 12)"),
    ("tip_v2_up", "equal", "atom ID, lumen-side tip of valve 2 upper leaflet (mol 21)"),
    ("tip_v2_lo", "equal", "atom ID, lumen-side tip of valve 2 lower leaflet (mol 22)"),
    ("ymax_lumen", "equal", "max |y| of the lumen: inner wall at the sinus top (m)"),
    ("r0_flex", "equal", "rest length of bond type 1, flexible axial/transverse = dx (m)"),
    ("r0_flex_diag", "equal", "rest length of bond type 2, flexible diagonal = sqrt(2) dx (m)"),
    ("r0_leaf", "equal", "rest length of bond type 3, leaflet lattice spacing (m)"),
    ("r0_leaf_diag", "equal", "rest length of bond type 4, leaflet diagonal (m)"),
    ("nfluid", "equal", "number of fluid particles (type 1)"),
    ("nsticky", "equal", "number of sticky fluid particles (type 2)"),
    ("nfixed", "equal", "number of fixed wall particles (type 3)"),
    ("nflex", "equal", "number of flexible wall particles incl. their anchors (mol 2, 3)"),
    ("nleaf", "equal", "number of leaflet particles incl. their anchors (mol 11-22)"),
    ("nanchor", "equal", "number of anchored solid particles (type 6)"),
    ("natoms", "equal", "number of particles in valve.data (checked by inputs/valve.in)"),
    ("nbonds", "equal", "number of LSM bonds in valve.data (checked by inputs/valve.in)"),
]
# derived values the deck uses as LAMMPS computed them before they moved into the scene:
# written to 17 digits (the deck's ${NAME} then gives the same 15 digits as before)
PARAM_VARS += [
    ("rstar_fsi", "equal", "r* of the 12-6 fluid-solid repulsion: its cutoff 2^(1/6) r* = fsi_reach dx (m)"),
    ("rstar_contact", "equal", "r* of the solid-solid contact repulsion: cutoff at dx (m)"),
    ("eps_scale", "equal", "similarity scaling of energies (eps, Krep): (dx/dx_ref)^2"),
    ("F_table1", "equal", "Table 1's contraction force per particle: F_ref dx/dx_ref (N per metre)"),
    ("Kb_flex_scale", "equal", "Kb_flex / Table 1's: (dx_ref/dx)^3 (Lfree/Lfree_ref)^4 (geometry/rules.py)"),
    ("Kb_leaf_scale", "equal", "Kb_leaf / Table 1's: (a_ref/a)^3 (Lfree/Lfree_ref)^4 (geometry/rules.py)"),
]
EXACT = {"rstar_fsi", "rstar_contact", "eps_scale", "F_table1", "Kb_flex_scale", "Kb_leaf_scale"}


def _g(v):
    return f"{v:.12g}"


def write_data(sc, path):
    lay, dx = sc.lay, sc.lay["dx"]
    p = sc.params
    d = derived(sc)
    n, nb = sc.natoms, len(sc.bonds)
    ids = np.arange(1, n + 1)
    with open(path, "w") as f:
        f.write(f"LAMMPS data file: dmpvalve two-valve vein, preset {p['preset']}, dx = {dx:g} m, "
                f"seed {p['seed']} (python3 -m geometry.valve)\n\n")
        f.write(f"{n} atoms\n{nb} bonds\n{len(TYPE_NAMES)} atom types\n{len(BOND_NAMES)} bond types\n\n")
        f.write(f"0 {_g(lay['Lx'])} xlo xhi\n{_g(-lay['ybox'])} {_g(lay['ybox'])} ylo yhi\n"
                f"{_g(-0.5 * dx)} {_g(0.5 * dx)} zlo zhi\n\nMasses\n\n")
        for t, name in TYPE_NAMES.items():
            m = d["mass_solid"] if t in contract.LSM_TYPES else d["mass"]
            f.write(f"{t} {_g(m)} # {name}\n")
        f.write("\nAtoms # bond\n\n")
        np.savetxt(f, np.column_stack([ids, sc.mol, sc.type, sc.x, sc.y, np.zeros(n)]),
                   fmt=["%d", "%d", "%d", "%.12g", "%.12g", "%d"])
        f.write("\nBonds\n\n")
        np.savetxt(f, np.column_stack([np.arange(1, nb + 1), sc.bonds[:, 2], sc.bonds[:, 0],
                                       sc.bonds[:, 1]]), fmt="%d")
        f.write("\ndmp_sph_state\n\n")
        state = np.zeros((n, 6))
        state[:, 0], state[:, 1] = ids, p["rho0"]
        state[np.isin(sc.type, contract.LSM_TYPES), 1] = d["rho_solid"]
        np.savetxt(f, state, fmt=["%d", "%.12g", "%d", "%d", "%d", "%d"])


def _var_line(name, style, value, comment):
    return f"variable {name:<18s} {style:<6s} {value:<22s} # {comment}"


def write_params(sc, path):
    d = derived(sc)
    p = sc.params
    lines = [f"# dmpvalve valve scene, preset {p['preset']}, dx = {d['dx']:g} m, seed {p['seed']}: "
             "written by python3 -m geometry.valve",
             "# SI units, 2D: masses, forces and energies per metre of depth. 'index' variables",
             "# can be overridden with -var NAME VALUE on the lmp command line.",
             *textwrap.wrap("Types: " + ", ".join(f"{t} {n}" for t, n in TYPE_NAMES.items()) +
                            ". Bond types: " + ", ".join(f"{b} {n}" for b, n in BOND_NAMES.items()) +
                            ". Mol IDs: " + ", ".join(f"{m} {n}" for m, n in
                                                      contract.MOL_NAMES.items()) + ".",
                            90, initial_indent="# ", subsequent_indent="# ")]
    for name, style, comment in PARAM_VARS:
        v = d[name]
        val = str(v) if isinstance(v, (int, np.integer)) else repr(float(v)) if name in EXACT \
            else _g(v)
        lines.append(_var_line(name, style, val, comment))
    lines += ["# --- the scene contract (geometry/contract.py): inputs/valve.in takes every type,",
              "# bond type, molecule and group from these lines"]
    lines += [_var_line(*row) for row in contract.lammps_variables()]
    lines += ["# --- the time-step rules (geometry/rules.py), evaluated where the deck uses them,",
              "# with its -var cfl and respa and the values above as they stand then"]
    lines += [_var_line(r.name, "equal", r.text, r.what) for r in rules.STEP_RULES]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def metadata(sc):
    lay = sc.lay
    c = sc.counts()
    table = {k: {"generated": c[k], "table1": TABLE1[k],
                 "rel_diff": (c[k] - TABLE1[k]) / TABLE1[k]}
             for k in ("total", "fluid", "sticky", "fixed", "flexible", "leaflet")}
    per_leaf = [c["per_leaflet"][str(m)] for m in MOL_LEAF.values()]
    table["per_leaflet"] = {"generated": per_leaf, "table1": TABLE1["per_leaflet"]}
    return {
        "generator": "geometry.valve",
        "format": contract.FORMAT,
        "preset": sc.params["preset"],
        "params": sc.params,
        "derived": derived(sc),
        "layout": {k: lay[k] for k in ("dx", "Lx", "Lv", "Lf", "D", "S", "Ls", "X0", "XF", "xs",
                                       "xtip", "y_base", "theta_deg", "ncol", "a_leaf", "gap",
                                       "surf", "leaf_free", "flex_free",
                                       "ymax_lumen", "ywall_out", "ybox", "band")},
        "counts": c,
        "table1": table if sc.params["dx"] == PRESETS["paper"] else None,
        "contract": contract.as_json(),
        "rules": {r.name: {"formula": r.text, "what": r.what} for r in rules.STEP_RULES},
        "bodies": sc.bodies,
        "leaflets": sc.leaflets,
        "near_leaflet": sc.near_leaflet,
        "sticky_draw": sc.sticky_draw,
    }


def write_json(sc, path):
    with open(path, "w") as f:
        json.dump(metadata(sc), f, indent=1)
        f.write("\n")


def write_outputs(sc, out, data=True, png=True, quiet=False):
    os.makedirs(out, exist_ok=True)
    files = []
    if data:
        files.append(os.path.join(out, DATA))
        write_data(sc, files[-1])
        progress(f"wrote {files[-1]}", quiet)
    files.append(os.path.join(out, PARAMS))
    write_params(sc, files[-1])
    files.append(os.path.join(out, JSON))
    write_json(sc, files[-1])
    if png:
        from geometry.preview import write_png
        files.append(os.path.join(out, PNG))
        write_png(sc, files[-1])
        progress(f"wrote {files[-1]}", quiet)
    return files
