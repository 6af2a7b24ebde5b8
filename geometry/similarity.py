"""The table of every derived parameter per preset (doc/scaling.md): what the similarity rules
of geometry/rules.py make of Table 1's values at each dx.

  /usr/bin/python3 -m geometry.similarity [--presets paper medium small tiny] [--markdown]

Builds each preset's scene in memory (nothing written) and prints its derived parameters, the
ratio of each to the paper preset's, and the time-step limits the deck derives from them
(dt_sp of the springs, dt_ac = cfl h/c0, the default step under the deck's respa and under
Verlet, with inputs/valve.in's own cfl and respa defaults).
"""
import argparse

from dmpvalve.lmp import deck_defaults
from dmpvalve.paths import VALVE_DECK
from geometry import rules
from geometry.build import build, derived
from geometry.params import PRESETS, default_params

# (key, what, unit, format): the rows of the table, in the order of doc/scaling.md
ROWS = [
    ("dx", "particle spacing", "m", ".3g"),
    ("h", "SPH support radius 2.5 dx", "m", ".3g"),
    ("mass", "fluid particle mass rho0 dx^2", "kg/m", ".4g"),
    ("mass_solid", "LSM particle mass 2e-5 kg dx/dx_ref", "kg/m", ".4g"),
    ("rho_solid", "LSM particle density mass_solid/dx^2", "kg/m^3", ".4g"),
    ("Kb_leaf", "leaflet spring K", "J/m^2 per m", ".4g"),
    ("Kb_flex", "flexible-wall spring K", "J/m^2 per m", ".4g"),
    ("Kb_leaf_scale", "Kb_leaf / Table 1's", "", ".4g"),
    ("Kb_flex_scale", "Kb_flex / Table 1's", "", ".4g"),
    ("gamma_leaf", "leaflet damping (fix viscous)", "kg/s", ".3g"),
    ("gamma_flex", "flexible-wall damping", "kg/s", ".3g"),
    ("gamma_bond_leaf", "leaflet spring dashpot (bond_style dmp/spring)", "kg/s", ".3g"),
    ("gamma_bond_flex", "flexible-wall spring dashpot", "kg/s", ".3g"),
    ("Krep", "12-6 repulsion K", "J/m", ".3g"),
    ("F_table1", "Table 1's force per wall particle", "N/m", ".3g"),
    ("F_contract", "the scene's force per wall particle", "N/m", ".3g"),
    ("eps_scale", "eps scale of the sweep (dx/dx_ref)^2", "", ".3g"),
    ("D", "lumen, centre to centre", "mm", ".4g"),
    ("gap", "tips' rest gap, centre to centre", "mm", ".4g"),
    ("gap_dx", "rest gap / dx", "", ".3g"),
    ("theta_deg", "leaflet angle", "deg", ".3g"),
    ("leaf_free", "leaflet free length", "mm", ".4g"),
    ("flex_free", "flexible strip free span", "mm", ".4g"),
    ("dt_sp", "springs' step 1/sqrt(12 Kb_leaf/mass_solid)", "s", ".3g"),
    ("dt_ac", "acoustic limit cfl h/c0 (the deck's cfl)", "s", ".3g"),
    ("respa", "springs' sub-steps per step (the deck's respa, auto)", "", "d"),
    ("dt_default", "default step", "s", ".3g"),
    ("dt_verlet", "Verlet step (respa 1)", "s", ".3g"),
    ("binding", "what sets the default step", "", "s"),
    ("natoms", "particles", "", "d"),
]
MM = {"D", "gap", "leaf_free", "flex_free"}


def preset_values(preset):
    """The derived parameters of a preset's scene, with its layout's lengths and steps."""
    sc = build(default_params(preset), quiet=True)
    d, lay = derived(sc), sc.lay
    v = dict(d)
    v.update(D=lay["D"], gap=lay["gap"], gap_dx=lay["gap"] / lay["dx"], theta_deg=lay["theta_deg"],
             leaf_free=lay["leaf_free"], flex_free=lay["flex_free"])
    vals = {"Kb_leaf": d["Kb_leaf"], "mass_solid": d["mass_solid"], "h": d["h"], "c0": d["c0"]}
    deck = deck_defaults(VALVE_DECK)
    cfl = rules.default_step(preset, deck["density"], deck["cfl"])[1]
    rd, r1 = rules.steps(vals, respa=deck["respa"], cfl=cfl), rules.steps(vals, respa=1, cfl=cfl)
    v.update(dt_sp=rd["dt_sp"], dt_ac=rd["dt_ac"], respa=rd["respa"], dt_default=rd["dt"],
             dt_verlet=r1["dt"], binding="acoustic" if rd["dt"] == rd["dt_ac"] else "springs")
    for k in MM:
        v[k] *= 1e3
    return v


def table(presets):
    vals = {p: preset_values(p) for p in presets}
    ref = vals.get("paper")
    head = "| quantity | unit | " + " | ".join(presets) + " |"
    lines = [head, "|" + "---|" * (2 + len(presets))]
    for key, what, unit, fmt in ROWS:
        cells = []
        for p in presets:
            x = vals[p][key]
            cell = format(x, fmt)
            if ref is not None and fmt not in ("s", "d") and p != "paper" and ref[key]:
                cell += f" ({x / ref[key]:.3g}x)"
            cells.append(cell)
        lines.append(f"| {what} (`{key}`) | {unit} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="+", default=list(PRESETS), choices=list(PRESETS))
    a = ap.parse_args(argv)
    print(table(a.presets))


if __name__ == "__main__":
    main()
