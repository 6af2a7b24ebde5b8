"""The rules that tie a scene's numbers together, each stated once.

**Similarity scalings.** Every length of the scene is physical; only the particle spacing
dx changes between presets. Fluid masses (rho0 dx^2, per metre of depth) and energies scale with
(dx / dx_ref)^2, so a particle's kinetic energy keeps its ratio to the 12-6 repulsion Krep
and to the 4-2 well depth eps, and forces per particle with dx / dx_ref; dx_ref is the
paper's 1e-4 m (the generator's parameter `dx_ref`). The generator applies them to Krep and
to the contraction force and writes the factors into the scene (`eps_scale`, `F_table1`)
for the sweep, the benchmarks and the tests.

**Solids (doc/scaling.md).** The leaflets (2 layers) and the flexible walls (3 layers) keep
their layer counts, so their thickness grows with the lattice spacing a ~ dx. A beam of
axial springs k = 2K at spacing a bends with stiffness (per metre of depth) D = K a^3
(2 layers) or 4.5 K a^3 (3 layers: 4 from the axial springs, 0.5 from the diagonals): to
keep the paper's D, K scales with (a_ref / a)^3. The anchored columns take a lattice spacing
of the free length at each clamp, and a leaflet's free length reaches to its tip particles'
outer surface, a/2 beyond their centres, so the free length Lfree of a body depends a little
on dx; the deflection under a load per length
(q Lfree^4 / D) and the bending frequencies (sqrt(D / (mu Lfree^4))) are both kept when D
scales with (Lfree / Lfree_ref)^4 too. The mass per length mu of a body is kept by a solid
particle mass m_ref dx / dx_ref (Table 1's m_ref = 2e-5 kg; the fluid's is rho0 dx^2, which
grows as dx^2), and the damping per length of
fix viscous by gamma ~ dx (the dashpot reading, bond_style dmp/spring, keeps instead each
spring's retardation time gamma/(2K), so its gamma scales with K); the solid's density in the SPH state is its mass over dx^2, so
that the no-slip coupling's volume m/rho stays dx^2. The stretching stiffness per length
(~ K a) cannot be kept with the bending one at a fixed layer count: it is lower by
(dx_ref / dx)^2 at coarse dx (doc/scaling.md says what that costs).

**Surfaces.** A solid particle stands for a square of side dx: the lumen and the leaflet
tips' rest gap are kept between surfaces, so their centres lie dx - dx_ref farther apart at
dx than at the paper's dx_ref (surface_offset).

**Time step.** Formulas in LAMMPS's syntax over named values (`v_NAME`): the generator
writes them into valve.params.in, where inputs/valve.in evaluates them with its own -var
values (cfl, respa, and any override of the scene's Kb_leaf, mass, h, c0), and Python
evaluates the same text (`Formula.__call__`), so the benchmarks choose their steps by the
rule the deck uses.
"""
import math
import re


def length_scale(dx, dx_ref):
    """Forces per particle scale with dx / dx_ref."""
    return dx / dx_ref


def energy_scale(dx, dx_ref):
    """Masses and energies (Krep, eps) per particle scale with (dx / dx_ref)^2."""
    return length_scale(dx, dx_ref) ** 2


def bending_stiffness_scale(a, a_ref, free, free_ref):
    """K(dx) / K_ref of a body on a lattice of spacing a (a_ref at the paper's dx) whose free
    length is `free` (free_ref): keeps D / Lfree^4 with D ~ K a^3."""
    return (a_ref / a) ** 3 * (free / free_ref) ** 4


def solid_mass(m_ref, dx, dx_ref):
    """Mass of a solid particle at dx: the paper's (m_ref at dx_ref) mass per length of a
    body at any dx."""
    return m_ref * dx / dx_ref


def damping_scale(dx, dx_ref):
    """fix viscous gamma(dx) / gamma_ref: the paper's damping per length of a body."""
    return dx / dx_ref


def dashpot_scale(spring_scale):
    """bond_style dmp/spring gamma(dx) / gamma_ref, for a body whose springs K scale by
    `spring_scale`: a dashpot in parallel with each spring makes the body a Kelvin-Voigt
    solid of retardation time tau = gamma / (2 K), and its bending mode n a damping ratio
    omega_n tau / 2; the similarity rules keep omega_n, so gamma scales with K."""
    return spring_scale


def surface_offset(dx, dx_ref):
    """How much farther apart two solids' particle centres lie at dx than at dx_ref when
    their surfaces (dx/2 beyond the centres) stay where they are."""
    return dx - dx_ref


class Formula:
    """A rule as a LAMMPS equal-style formula over v_NAME values, evaluable in Python."""

    def __init__(self, name, text, what):
        self.name, self.text, self.what = name, text, what

    def names(self):
        return sorted(set(re.findall(r"\bv_(\w+)", self.text)))

    def __call__(self, **values):
        missing = set(self.names()) - set(values)
        if missing:
            raise KeyError(f"{self.name} = {self.text} needs {sorted(missing)}")
        expr = re.sub(r"\bv_(\w+)", lambda m: f"({float(values[m.group(1)])!r})", self.text)
        return float(eval(expr.replace("^", "**"), {"__builtins__": {}},
                          {"sqrt": math.sqrt, "ceil": math.ceil}))


# 1/omega of the stiffest springs, the leaflets', omega = sqrt(12 K_b / m) ~ the highest
# lattice frequency: half the Verlet limit 2/omega of a triangular lattice (the leaflets'
# square lattice with diagonals has omega_max dt ~ 1.15, stable)
SPRING_STEP = Formula("dt_sp", "1.0/sqrt(12.0*v_Kb_leaf/v_mass_solid)",
                      "springs' step 1/omega, omega = sqrt(12 Kb_leaf/m_solid) (s)")
# the acoustic limit: cfl h / c0 (cfl: the deck's -var cfl)
ACOUSTIC_STEP = Formula("dt_ac", "v_cfl*v_h/v_c0", "acoustic limit cfl h/c0 (s)")
# the springs' sub-steps per step by default (-var respa auto): the fewest that keep the
# springs' step dt/N within dt_sp when dt is the acoustic limit. Under the similarity rules
# the springs' step grows as dx^2 and the fluid's as dx, so at predict's 0.0625 h/c0 this is
# 1 (run_style verlet: no sub-cycling, whose inner passes would buy nothing) at tiny and
# small, 2 at medium and 3 at the paper's dx; with ab2 at 0.125 h/c0, 2 at small. The
# small factor keeps an exact ratio from rounding up
RESPA_AUTO = Formula("respa_auto", "1+(v_dt_ac>v_dt_sp)*(ceil(v_dt_ac/v_dt_sp*(1-1e-12))-1)",
                     "springs' sub-steps by default (-var respa auto): ceil(dt_ac/dt_sp)")
# the step the deck takes unless told (-var dt): respa spring steps (respa sub-steps of
# dt_sp each), at most the acoustic limit
DECK_STEP = Formula("dt_auto",
                    "(v_dt_ac<v_respa*v_dt_sp)*v_dt_ac+(v_dt_ac>=v_respa*v_dt_sp)*v_respa*v_dt_sp",
                    "default dt: respa springs' steps, at most the acoustic limit (s)")
STEP_RULES = (SPRING_STEP, ACOUSTIC_STEP, RESPA_AUTO, DECK_STEP)


# the fluid's step inputs/valve.in takes by default (-var density auto, -var cfl auto;
# doc/fix_dmp_sph.md, "The sweep at ab2's step"): ab2 at every preset since its corrector
# was mended and the sweep at 0.125 h/c0 judged against predict's at 0.0625 (two draws
# each), and each rule's own step in h/c0
DEFAULT_DENSITY = "ab2"
DEFAULT_CFL = {"ab2": 0.125, "predict": 0.0625, "halfstep": 0.0625}


def default_step(preset, density="auto", cfl="auto"):
    """(density rule, cfl) the deck runs `preset` with, for its -var density and -var cfl
    (auto, or a value given); every preset has the same default today, the argument keeps
    the callers' question as the deck asks it."""
    rule = DEFAULT_DENSITY if density == "auto" else density
    if rule not in DEFAULT_CFL:
        raise ValueError(f"density {rule!r}: the deck's rules are {sorted(DEFAULT_CFL)}")
    return rule, DEFAULT_CFL[rule] if str(cfl) == "auto" else float(cfl)


def as_referenced(value):
    """An equal-style variable's value as another formula sees it through v_NAME: LAMMPS
    hands it on as its 15-digit text."""
    return float(f"{value:.15g}")


def steps(values, respa, cfl):
    """dt_sp, dt_ac, respa_auto and the deck's default dt (as LAMMPS computes them, to the
    last bit) for the scene's values (name -> number or valve.params.in text) at `respa`
    spring steps per step ("auto": respa_auto, as the deck's default) and acoustic factor
    `cfl`; dt: the step the deck takes, $(v_dt_auto); respa: the sub-steps it takes."""
    v = dict(values, respa=respa, cfl=cfl)
    out = {}
    for rule in STEP_RULES:
        if rule is DECK_STEP and str(respa) == "auto":
            v["respa"] = int(out[RESPA_AUTO.name])
        out[rule.name] = rule(**v)
        v[rule.name] = as_referenced(out[rule.name])
    out["dt"] = v[DECK_STEP.name]
    out["respa"] = int(v["respa"])
    return out
