"""The scene contract: how a valve scene names its parts in LAMMPS's numbers.

The generator is the one home of these numbers. It writes them into the scene folder twice:
as LAMMPS variables in valve.params.in (`type_NAME`, `bond_NAME`, `group_NAME`,
`types_NAME`), from which inputs/valve.in takes every type, bond type, molecule and group,
and into valve.json (`contract`), from which the analysis takes them through
`geometry.scene.load()`. Nothing else states them.
"""

# of the scene folder; geometry.scene.load() and inputs/valve.in check it. 3: the similarity
# rules (doc/scaling.md); 4: the sticky particles start at least sqrt(10) dx apart, outside
# the 4-2 reach (geometry/build.py, draw_sticky); 5: the springs' sub-steps by default
# (geometry/rules.py, respa_auto); 6: the springs' dashpots, gamma_bond_leaf and
# gamma_bond_flex (the damping read as bond_style dmp/spring, doc/scaling.md)
FORMAT = 6
# the scene folder's files (geometry.writers writes them, geometry.scene reads them)
DATA, PARAMS, JSON, PNG = "valve.data", "valve.params.in", "valve.json", "valve.png"

# atom types (valve.data's Atoms and Masses): name -> number, and what each is
T_FLUID, T_STICKY, T_FIXED, T_FLEX, T_LEAF, T_ANCHOR = 1, 2, 3, 4, 5, 6
# the LSM bodies' types: their particles carry the solid mass (geometry.rules.solid_mass)
LSM_TYPES = (T_FLEX, T_LEAF, T_ANCHOR)
TYPES = {"fluid": T_FLUID, "sticky": T_STICKY, "fixed": T_FIXED, "flexible": T_FLEX,
         "leaflet": T_LEAF, "anchor": T_ANCHOR}
TYPE_NAMES = {T_FLUID: "fluid", T_STICKY: "sticky fluid", T_FIXED: "fixed wall",
              T_FLEX: "flexible wall", T_LEAF: "leaflet", T_ANCHOR: "anchored solid"}

# bond types (valve.data's Bonds)
B_FLEX, B_FLEX_DIAG, B_LEAF, B_LEAF_DIAG = 1, 2, 3, 4
BOND_TYPES = {"flex": B_FLEX, "flex_diag": B_FLEX_DIAG, "leaf": B_LEAF,
              "leaf_diag": B_LEAF_DIAG}
BOND_NAMES = {B_FLEX: "flexible axial/transverse (r0 = dx)",
              B_FLEX_DIAG: "flexible diagonal (r0 = sqrt(2) dx)",
              B_LEAF: "leaflet nearest neighbours (r0 = r0_leaf)",
              B_LEAF_DIAG: "leaflet diagonal (r0 = sqrt(2) r0_leaf)"}

# molecule IDs: one per body
MOL_FLUID, MOL_FIXED = 0, 1
MOL_FLEX = {1: 2, 2: 3}                                   # section -> mol ID
MOL_LEAF = {(1, "up"): 11, (1, "lo"): 12, (2, "up"): 21, (2, "lo"): 22}
MOL_NAMES = {MOL_FLUID: "fluid and sticky", MOL_FIXED: "fixed walls",
             MOL_FLEX[1]: "flexible section 1 (valve 1 -> valve 2), upper and lower",
             MOL_FLEX[2]: "flexible section 2 (valve 2 -> image of valve 1)",
             MOL_LEAF[(1, "up")]: "valve 1 upper leaflet", MOL_LEAF[(1, "lo")]: "valve 1 lower leaflet",
             MOL_LEAF[(2, "up")]: "valve 2 upper leaflet", MOL_LEAF[(2, "lo")]: "valve 2 lower leaflet"}

# the groups of inputs/valve.in, in the order it defines them: name -> (style, IDs, what)
GROUPS = {
    "fluid": ("type", (T_FLUID, T_STICKY), "the fluid, sticky particles included (fix dmp/sph)"),
    "sticky": ("type", (T_STICKY,), "the sticky particles"),
    "fixedwall": ("type", (T_FIXED,), "the fixed wall (fix dmp/sph stationary)"),
    "flexible": ("type", (T_FLEX,), "the flexible walls, anchors excepted (fix dmp/contract)"),
    "leaflet": ("type", (T_LEAF,), "the leaflets, anchors excepted"),
    "anchor": ("type", (T_ANCHOR,), "the anchored solid particles (never move)"),
    "solid": ("type", (T_FLEX, T_LEAF, T_ANCHOR), "the LSM bodies"),
    "moving_solid": ("type", (T_FLEX, T_LEAF), "the LSM particles that move (fix nve)"),
    "flex1": ("molecule", (MOL_FLEX[1],), "flexible section 1, contracted first"),
    "flex2": ("molecule", (MOL_FLEX[2],), "flexible section 2, contracted second"),
}

# type ranges of the deck's pair coefficients (I*J): name -> (types, what); "solids" are all
# solid particles, where the deck's group "solid" holds the LSM bodies only
TYPE_SETS = {
    "sph": ((T_FLUID, T_STICKY, T_FIXED), "the SPH particles: fluid, sticky, fixed wall"),
    "fluid": ((T_FLUID, T_STICKY), "the fluid, sticky particles included"),
    "lsm": ((T_FLEX, T_LEAF, T_ANCHOR), "the LSM bodies: flexible walls, leaflets, anchors"),
    "solids": ((T_FIXED, T_FLEX, T_LEAF, T_ANCHOR),
               "every solid particle, fixed wall and LSM bodies (contact)"),
}


def type_range(types):
    """LAMMPS's I*J for a run of consecutive types (I for one type)."""
    lo, hi = min(types), max(types)
    if sorted(types) != list(range(lo, hi + 1)):
        raise ValueError(f"types {types} are not consecutive: no I*J range holds them")
    return str(lo) if lo == hi else f"{lo}*{hi}"


def lammps_variables():
    """The contract as (name, style, value, comment) rows of valve.params.in."""
    rows = [("scene_format", "equal", str(FORMAT),
             "format of the scene folder (inputs/valve.in and geometry.scene check it)")]
    rows += [(f"type_{n}", "equal", str(t), f"atom type: {TYPE_NAMES[t]}") for n, t in TYPES.items()]
    rows += [(f"bond_{n}", "equal", str(b), f"bond type: {BOND_NAMES[b]}")
             for n, b in BOND_TYPES.items()]
    rows += [(f"group_{n}", "string", '"{} {}"'.format(style, " ".join(map(str, ids))),
              f"group {n}: {what}") for n, (style, ids, what) in GROUPS.items()]
    rows += [(f"types_{n}", "string", type_range(types), what)
             for n, (types, what) in TYPE_SETS.items()]
    return rows


def as_json():
    """The contract as valve.json's `contract` (JSON keys are strings)."""
    return {
        "format": FORMAT,
        "types": {n: {"id": t, "what": TYPE_NAMES[t]} for n, t in TYPES.items()},
        "bond_types": {n: {"id": b, "what": BOND_NAMES[b]} for n, b in BOND_TYPES.items()},
        "molecules": {str(m): what for m, what in MOL_NAMES.items()},
        "groups": {n: {"style": style, "ids": list(ids), "what": what}
                   for n, (style, ids, what) in GROUPS.items()},
        "type_sets": {n: {"types": list(types), "range": type_range(types), "what": what}
                      for n, (types, what) in TYPE_SETS.items()},
    }
