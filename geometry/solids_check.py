"""A solids-only check of the scene's LSM bodies at every preset: does a coarse preset's
leaflet and flexible strip bend like the paper-resolution body?

    /usr/bin/python3 -m geometry.solids_check [--presets tiny small medium] [--lmp lmp]
        [--out DIR] [--nve-presets ...] [--json FILE]

For a preset it builds ONE upper leaflet of valve 1 (`shapes.leaflet(0, lay)`, a cantilever:
its base columns are anchored) and ONE upper flexible strip (`shapes.flex_strip(0, lay)`,
clamped-clamped: anchored at both ends) as geometry.build does, with the preset's spring K
and solid mass (`build.solid_parameters`), both bond types at the same K (inputs/valve.in's
bond_coeff lines) and the rest lengths of `build.rest_lengths`, and measures with LAMMPS
(units si, 2D, bond_style harmonic, no pair style; the anchors held by fix setforce in the
minimization and integrated by nothing, as in the scene):

* the static deflection under a uniform pressure q (N/m per metre of depth) on the lumen-side
  layer (j = 0), a force q * spacing on each of its non-anchored particles: on the leaflet
  along -nrm (perpendicular to it, away from the wall, toward the axis), observed at the
  lumen-side tip particle; on the strip along -y (toward the axis), observed as the mean of
  the midspan column(s). Positive deflections are along the load.
* the first bending frequency: from that static state the load is removed and the body rings
  freely (NVE, no damping, enforce2d) for 1.5 periods of the beam-theory estimate; the period
  is twice the mean spacing of the interpolated zero crossings of the observed displacement.

Python computes both from the lattice's linear stiffness matrix (2K n n^T per bond: E =
K (r - r0)^2 is a spring of constant 2K): the static deflection by a sparse solve and omega1
by eigsh of K v = omega^2 M v over the free particles (M = m; the anchors' rows removed).
`compare` gives each preset's relative error against the paper preset's (geometry/rules.py:
the similarity rules keep q Lfree^4 / D and D / (mu Lfree^4), so both should agree).

**The static state.** LAMMPS's minimizers cannot find it from the rest lattice in useful time
beyond the tiny preset: the stiffness matrix's condition number (omega_max / omega1)^2 is
5e5 at tiny and 2e9 at paper, where CG's inexact line searches stall within a few percent of
the load's deflection and HFTN needs ~10^5 force evaluations per 1e-3 of it. So Python finds
the harmonic lattice's own static state (geometrically nonlinear: Newton's method on E =
sum K (r - r0)^2 - f.u, from the linear solution), LAMMPS starts `minimize` there (start=
"newton", CG) and its forces say whether that is its equilibrium: `start.fnorm_rel`, their
norm over the load's, is the round-off (1e-10 at tiny, 1e-4 on the paper strip, whose springs'
forces are ~1e4 times the load) for the same lattice, 0.01 for a 1% different K, 0.5 for K/2.
The minimization then stops (force tolerance 1e-3 of the load) or moves the state (at tiny
it takes up such a K error; at paper it stops at its iteration limit, far from the
tolerance: `minimize.fnorm_rel` says so). start="rest" (HFTN) makes LAMMPS find the state
alone, which converges at the tiny preset: the tests check it gives the same deflection,
and that it is linear in the load.

**Beam theory** (per metre of depth): the axial springs k = 2K at the layers' heights give
D = K a^3 for the 2-layer leaflet; for the 3-layer strip they give 4 K a^3 and the diagonals
another K a^3 / 2 (after the lattice's Poisson relaxation), D = 4.5 K a^3 (the eigen and
static solves confirm it to 0.1% at the paper's dx; geometry/rules.py uses it). mu = layers * m / spacing;
omega1 = 3.516 (cantilever), 22.37 (clamped-clamped) sqrt(D / (mu Lfree^4)).

**Loads.** The leaflet's q gives a tip deflection of 1% of its free length at the paper's dx
(a cantilever's free end has no membrane stiffening). The strip is clamped at both ends: its
midspan deflection w stretches it, stiffening it by ~w^2 / (16 r^2), r ~ 0.75 dx its radius
of gyration; 1% of its free length would be 2.4 thicknesses at the paper's dx, far from
linear (the harmonic lattice then deflects 0.64 of the linear deflection at paper, 0.96 at
tiny, whose thicker strip stretches less), so its q gives 2% of the paper strip's thickness
(2 dx_ref) instead (~2e-4 stiffening at paper). The same q serves every preset.

**Cost.** dt = 1/omega_max (Gershgorin's bound, >= the lattice's omega_max: at most half the
Verlet limit, the scene's dt_sp margin; omega1 dt <= 1.4e-3 keeps Verlet's frequency error
below 1e-7). The ring-down takes ~(Lfree / a)^2 steps of ~Lfree / a particles: the paper
bodies cost 8x medium's and 512x tiny's, ~22 s of the check's ~28 s. `--nve-presets`
chooses where it runs; elsewhere the frequency is the eigen one (which the NVE runs check
within 3% where they run), marked in the table.
"""
import argparse
import json
import math
import os
import re
import sys
import tempfile
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from geometry import build, params as gparams, shapes
from geometry.contract import B_FLEX, B_FLEX_DIAG, B_LEAF, B_LEAF_DIAG
from geometry.params import N_FLEX_LAYERS, N_LEAF_LAYERS, PRESETS

REFERENCE = "paper"
BODIES = ("leaflet", "strip")
# beam theory: omega1 = C sqrt(D / (mu L^4)), static w = q L^4 / (W D)
CANTILEVER = dict(omega_coef=3.516, w_coef=8.0)
CLAMPED = dict(omega_coef=22.37, w_coef=384.0)
# D / (K a^3) of a lattice body by its layer count (module docstring)
BENDING_FACTOR = {2: 1.0, 3: 4.5}
# the loads' targets at the paper's dx (module docstring): leaflet tip deflection / free
# length, strip midspan deflection / thickness
LEAF_TARGET, STRIP_TARGET = 0.01, 0.02
DT_FACTOR = 1.0          # dt = DT_FACTOR / omega_max (Gershgorin's bound)
RING_PERIODS = 1.5       # NVE length in periods of the beam-theory estimate
SAMPLES_PER_PERIOD = 400
DEFAULT_NVE = tuple(PRESETS)
# the minimization by start (module docstring): min_style, max iterations and the force
# tolerance relative to the load's force norm: from Newton's state above the round-off of
# the forces at the paper's dx (~1e-4 of the load on the strip, whose springs' forces are
# ~1e4 times the load); from rest tighter, as HFTN's inner iterations stop on it too (at
# 1e-3 they stall at 1% of the deflection)
MINIMIZE = {"newton": ("cg", 1000, 1e-3), "rest": ("hftn", 1000, 1e-7)}
FTOL_REL = MINIMIZE["newton"][2]
MAXEVAL = 10 ** 6


class SolidsCheckError(RuntimeError):
    """A measurement that did not come out: says what was run and what went wrong."""


# ---------------------------------------------------------------------------------------
# The bodies, as the generator builds them
# ---------------------------------------------------------------------------------------

def body(name, preset):
    """One body of the preset's scene, as geometry.build makes it, with what the check needs:
    x, y, anchor (mask), bonds (0-based i, j, type 1 axial / 2 diagonal), spacing a, K,
    rest lengths, particle mass, layers, free length, the loaded particles (lumen-side layer,
    not anchored), the load's unit direction, the observed particles and the support."""
    p = gparams.default_params(preset)
    lay = gparams.layout(p)
    sol = build.solid_parameters(p, lay)
    r0 = build.rest_lengths(lay)
    if name == "leaflet":
        x, y, anchor, tip = shapes.leaflet(0, lay)
        a, K, L, layers = lay["a_leaf"], sol["Kb_leaf"], lay["leaf_free"], N_LEAF_LAYERS
        gamma, gamma_bond = sol["gamma_leaf"], sol["gamma_bond_leaf"]
        nrm = np.array([lay["sin_t"], lay["cos_t"]])          # toward the wall
        j = np.rint(((x - x[0]) * nrm[0] + (y - y[0]) * nrm[1]) / a).astype(int)
        direction = -nrm                                      # away from the wall
        observed = np.zeros(len(x), bool)
        observed[tip] = True
        rest, support = (r0[B_LEAF], r0[B_LEAF_DIAG]), CANTILEVER
    elif name == "strip":
        x, y, anchor = shapes.flex_strip(0, lay)
        a, K, L, layers = lay["dx"], sol["Kb_flex"], lay["flex_free"], N_FLEX_LAYERS
        gamma, gamma_bond = sol["gamma_flex"], sol["gamma_bond_flex"]
        j = np.rint((y - y.min()) / a).astype(int)            # j = 0: the lumen side
        i = np.rint((x - x.min()) / a).astype(int)
        direction = np.array([0.0, -1.0])                     # toward the axis
        # the midspan: the middle column, or the two around it for an even column count
        observed = np.abs(i - (lay["nf"] - 1) / 2) <= 0.5
        rest, support = (r0[B_FLEX], r0[B_FLEX_DIAG]), CLAMPED
    else:
        raise SolidsCheckError(f"unknown body {name!r}: use one of {', '.join(BODIES)}")
    bonds = shapes.lattice_bonds(x, y, a, 1, 2)
    return dict(name=name, preset=preset, dx=lay["dx"], x=x, y=y, anchor=anchor, bonds=bonds,
                a=a, K=K, r0=rest, mass=sol["mass_solid"], layers=layers, L=L,
                gamma=gamma, gamma_bond=gamma_bond,
                loaded=(j == 0) & ~anchor, direction=direction, observed=observed,
                support=support)


def beam(b):
    """Euler-Bernoulli estimates of a body: D, mu, the deflection per unit q and omega1."""
    D = BENDING_FACTOR[b["layers"]] * b["K"] * b["a"] ** 3
    mu = b["layers"] * b["mass"] / b["a"]
    s = b["support"]
    return dict(D=D, mu=mu, w_per_q=b["L"] ** 4 / (s["w_coef"] * D),
                omega=s["omega_coef"] * math.sqrt(D / (mu * b["L"] ** 4)))


def load_q(name):
    """The pressure q (N/m per metre of depth) of a body, the same at every preset: from the
    paper body's beam estimate (module docstring: Loads)."""
    ref = body(name, REFERENCE)
    w = LEAF_TARGET * ref["L"] if name == "leaflet" else \
        STRIP_TARGET * (N_FLEX_LAYERS - 1) * ref["a"]
    return w / beam(ref)["w_per_q"]


# ---------------------------------------------------------------------------------------
# The lattice, in Python: stiffness, forces, linear and Newton statics, eigenfrequency
# ---------------------------------------------------------------------------------------

def centred(b):
    """The body's positions (n, 2) shifted to its centroid, as the deck has them (a rigid
    shift: smaller coordinates, less round-off in the tiny displacements)."""
    xy = np.column_stack([b["x"], b["y"]])
    return xy - xy.mean(axis=0)


def bond_state(b, u=None):
    """Per bond at displacements u (n, 2; None: at rest): unit vector n (i -> j), length r
    and rest length r0."""
    xy = centred(b) if u is None else centred(b) + u
    i, j = b["bonds"][:, 0], b["bonds"][:, 1]
    d = xy[j] - xy[i]
    r = np.linalg.norm(d, axis=1)
    return d / r[:, None], r, np.asarray(b["r0"])[b["bonds"][:, 2] - 1]


def stiffness(b, u=None):
    """The lattice's stiffness matrix (2n x 2n, x and y per particle) at displacements u
    (None: at rest, the linear one). E = K (r - r0)^2 is a spring of constant 2K: per bond
    2K [n n^T + (1 - r0/r) (1 - n n^T)], the second term (tension's) zero at rest."""
    n, r, r0 = bond_state(b, u)
    nn = n[:, :, None] * n[:, None, :]
    k = 2.0 * b["K"] * (nn + (1.0 - r0 / r)[:, None, None] * (np.eye(2) - nn))   # (nb, 2, 2)
    i, j = b["bonds"][:, 0], b["bonds"][:, 1]
    ci, cj = 2 * i[:, None] + np.arange(2), 2 * j[:, None] + np.arange(2)        # (nb, 2)
    rows, cols, vals = [], [], []
    for rr, cc, sign in ((ci, ci, 1), (cj, cj, 1), (ci, cj, -1), (cj, ci, -1)):
        rows.append(np.broadcast_to(rr[:, :, None], k.shape).ravel())
        cols.append(np.broadcast_to(cc[:, None, :], k.shape).ravel())
        vals.append(sign * k.ravel())
    size = 2 * len(b["x"])
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(size, size))


def spring_forces(b, u):
    """The springs' forces (2n) on the particles at displacements u (n, 2)."""
    n, r, r0 = bond_state(b, u)
    t = (2.0 * b["K"] * (r - r0))[:, None] * n        # pulls j toward i when stretched
    f = np.zeros((len(b["x"]), 2))
    np.add.at(f, b["bonds"][:, 0], t)
    np.add.at(f, b["bonds"][:, 1], -t)
    return f.ravel()


def load_vector(b, q):
    """Forces (2n) of the pressure q: q * a on each loaded particle, along the load."""
    f = np.zeros((len(b["x"]), 2))
    f[b["loaded"]] = q * b["a"] * b["direction"]
    return f.ravel()


def observe(b, u):
    """The observed displacement along the load: mean over the observed particles."""
    u = np.reshape(u, (-1, 2))[b["observed"]]
    return float(np.mean(u @ b["direction"]))


def free_dofs(b):
    return np.repeat(~b["anchor"], 2)


def linear(b, q):
    """The linear lattice's static displacements u (n, 2) and deflection under q, omega1
    (eigsh, shift-invert about 0), a bound on omega_max (Gershgorin: the largest absolute
    row sum of K / m) and the load's work f.u."""
    free = free_dofs(b)
    Kf = stiffness(b)[free][:, free].tocsc()
    u, f = np.zeros(len(free)), load_vector(b, q)
    u[free] = sla.spsolve(Kf, f[free])
    lam, phi = sla.eigsh(Kf, k=1, sigma=0.0, which="LM")
    omega_max = math.sqrt(abs(Kf).sum(axis=1).max() / b["mass"])
    return dict(u=u.reshape(-1, 2), deflection=observe(b, u), omega=math.sqrt(lam[0] / b["mass"]),
                omega_max=omega_max, work=float(f @ u), mode=phi[:, 0])


def modal_damping(b, mode, omega1):
    """The first bending mode's damping ratio under each reading of Table 1's k_v (the
    scene's gamma at this dx): zeta = phi^T C phi / (2 omega1 phi^T M phi) over the free
    particles, C = gamma I for fix viscous (every particle dragged at its absolute
    velocity) and C = sum gamma_bond n n^T over the bonds for a dashpot on each spring
    (bond_style dmp/spring: the rest stiffness matrix with 2K -> gamma_bond). Above 1 the
    mode is overdamped and relaxes in about 2 zeta / omega1."""
    free = free_dofs(b)
    dashpots = stiffness(dict(b, K=0.5 * b["gamma_bond"]))[free][:, free]
    mass = b["mass"] * float(mode @ mode)
    return dict(viscous=b["gamma"] * float(mode @ mode) / (2.0 * omega1 * mass),
                bond=float(mode @ (dashpots @ mode)) / (2.0 * omega1 * mass))


def equilibrium(b, q, u, most=20):
    """The harmonic lattice's own (geometrically nonlinear) static state under q by Newton's
    method from u (n, 2), down to the round-off of its forces: the minimization's start,
    which LAMMPS's forces then check. Returns (u, relative residual |R| / |f|, free
    particles)."""
    free, f = free_dofs(b), load_vector(b, q)
    fn, u = np.linalg.norm(f), u.ravel().copy()

    def residual(v):
        return (f + spring_forces(b, v.reshape(-1, 2)))[free]

    res, last = residual(u), np.inf
    for _ in range(most):
        rel = np.linalg.norm(res) / fn
        if rel < 1e-12 or rel > 0.5 * last:        # converged, or at the round-off floor
            return u.reshape(-1, 2), float(rel)
        last = rel
        u[free] += sla.spsolve(stiffness(b, u.reshape(-1, 2))[free][:, free].tocsc(), res)
        res = residual(u)
    raise SolidsCheckError(f"{b['preset']} {b['name']}: Newton's method did not converge in "
                           f"{most} steps (residual {last:.3g} of the load): a load far "
                           "beyond the linear range?")


# ---------------------------------------------------------------------------------------
# The LAMMPS measurement
# ---------------------------------------------------------------------------------------

DECK = """\
# geometry.solids_check: one LSM body of the valve scene alone. Static state under a
# uniform load on its lumen-side layer (minimize, from the displacements in ${guess}_x.txt
# and _y.txt when guessed = 1), then, with nsteps > 0, its free ring-down (NVE, no damping)
# from that state, the observed displacement every nevery steps into ${trace}.
# Atom types: 1 free, 2 free and loaded, 3 anchored (held in the minimization, integrated
# by nothing); molecule 1: the observed particles. Prints SOLIDS_START and SOLIDS_STATIC
# w=... (the observed displacement along the load, m) fnorm=... (N per metre of depth: the
# residual forces' norm).
# K, m and the forces are per metre of depth: the deck models a body ${depth} m deep (each
# of them times depth; deflections and frequencies are the same), so that its energies
# clear the minimizer's absolute threshold (EMACH = 1e-8 in LAMMPS's line searches), which
# the ~1e-7 J of a metre of these bodies would not.
units       si
dimension   2
boundary    f f p
atom_style  bond
atom_modify map array
read_data   ${data}
mass        * $(v_m*v_depth)
bond_style  harmonic
bond_coeff  1 $(v_K*v_depth) ${r0_axial}
bond_coeff  2 $(v_K*v_depth) ${r0_diag}
comm_modify cutoff $(3*v_a)
neighbor    $(0.3*v_a) bin
group free     type 1 2
group loaded   type 2
group anchor   type 3
group observed molecule 1

compute dsp all displace/atom
if "${guessed} == 1" then &
   "variable gx atomfile ${guess}_x.txt" "variable gy atomfile ${guess}_y.txt" &
   "displace_atoms all move v_gx v_gy 0.0 units box"
compute obs observed reduce ave c_dsp[1] c_dsp[2]
variable w equal c_obs[1]*${ex}+c_obs[2]*${ey}
thermo_style custom step pe fnorm v_w
thermo_modify format float %.10e
thermo 1000

fix hold anchor setforce 0.0 0.0 0.0
fix load loaded addforce $(v_fx*v_depth) $(v_fy*v_depth) 0.0
fix_modify load energy yes
fix 2d   all enforce2d
run 0
print "SOLIDS_START w=$(v_w:%.15e) fnorm=$(fnorm/v_depth:%.6e)"
min_style ${min_style}
min_modify dmax ${dmax}
minimize 0.0 $(v_ftol*v_depth) ${maxiter} ${maxeval}
print "SOLIDS_STATIC w=$(v_w:%.15e) fnorm=$(fnorm/v_depth:%.6e)"

if "${nsteps} == 0" then quit
unfix load
unfix hold
velocity all set 0.0 0.0 0.0
reset_timestep 0
timestep ${dt}
fix nve free nve
thermo ${nsteps}
fix trace all print ${nevery} "$(step) $(v_w:%.15e)" file ${trace} screen no
run ${nsteps}
"""


def write_data(path, b):
    """A read_data file of the body (atom_style bond), at its centred() positions."""
    x, y = centred(b).T
    n, a, pad = len(x), b["a"], 10 * b["a"]
    atype = np.where(b["anchor"], 3, np.where(b["loaded"], 2, 1))
    mol = b["observed"].astype(int)
    lines = ["geometry.solids_check: one LSM body", "",
             f"{n} atoms", f"{len(b['bonds'])} bonds", "3 atom types", "2 bond types", "",
             f"{x.min() - pad:.17g} {x.max() + pad:.17g} xlo xhi",
             f"{y.min() - pad:.17g} {y.max() + pad:.17g} ylo yhi",
             f"{-a / 2:.17g} {a / 2:.17g} zlo zhi", "", "Masses", ""]
    lines += [f"{t} {b['mass']:.17g}" for t in (1, 2, 3)]
    lines += ["", "Atoms # bond", ""]
    lines += [f"{k + 1} {mol[k]} {atype[k]} {x[k]:.17g} {y[k]:.17g} 0.0" for k in range(n)]
    lines += ["", "Bonds", ""]
    lines += [f"{k + 1} {t} {i + 1} {j + 1}" for k, (i, j, t) in enumerate(b["bonds"])]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def write_guess(prefix, u):
    """The displacements u (n, 2) as two atomfile variables' files PREFIX_x.txt, _y.txt
    (a set: its line count, then "ID value" lines)."""
    ids = np.arange(1, len(u) + 1)
    for c, name in enumerate("xy"):
        np.savetxt(f"{prefix}_{name}.txt", np.column_stack([ids, u[:, c]]),
                   fmt=["%d", "%.17g"], header=str(len(u)), comments="")


def min_stats(stdout):
    """What LAMMPS says about its minimization: stopping criterion, iterations, force
    evaluations."""
    crit = re.search(r"Stopping criterion = (.*)", stdout)
    it = re.search(r"Iterations, force evaluations = (\d+) (\d+)", stdout)
    return dict(stop=crit.group(1).strip() if crit else "?",
                iterations=int(it.group(1)) if it else -1,
                evaluations=int(it.group(2)) if it else -1)


def run_lammps(b, q, folder, lmp=None, guess=None, start="newton", nsteps=0, dt=0.0,
               nevery=1, depth=1.0):
    """Runs DECK on the body under q: LAMMPS's state at the start (the rest lattice, or
    displaced by guess (n, 2)) and after minimize (SOLIDS_START, SOLIDS_STATIC: dicts), its
    minimization's stats and, with nsteps > 0, the ring-down trace (times, displacements).
    depth: the body's depth in the deck (m; DECK says why)."""
    from dmpvalve import lmp as driver
    os.makedirs(folder, exist_ok=True)
    tag = f"{b['preset']}_{b['name']}"
    deck, data = os.path.join(folder, "solids_check.in"), os.path.join(folder, f"{tag}.data")
    trace = os.path.join(folder, f"{tag}_trace.txt")
    prefix = os.path.join(folder, f"{tag}_guess")
    with open(deck, "w") as fh:
        fh.write(DECK)
    write_data(data, b)
    if guess is not None:
        write_guess(prefix, guess)
    if os.path.exists(trace):
        os.remove(trace)
    style, maxiter, ftol_rel = MINIMIZE[start]
    fp = q * b["a"] * b["direction"]
    fnorm = math.hypot(*fp) * math.sqrt(np.count_nonzero(b["loaded"]))
    v = dict(data=data, trace=trace, guessed=int(guess is not None), guess=prefix,
             depth=repr(depth), m=repr(b["mass"]), K=repr(b["K"]), r0_axial=repr(b["r0"][0]),
             r0_diag=repr(b["r0"][1]), a=repr(b["a"]), ex=repr(b["direction"][0]),
             ey=repr(b["direction"][1]), fx=repr(fp[0]), fy=repr(fp[1]),
             min_style=style, dmax=repr(b["a"] if guess is None else 0.01 * b["a"]),
             ftol=repr(ftol_rel * fnorm), maxiter=maxiter, maxeval=MAXEVAL,
             nsteps=int(nsteps), dt=repr(dt), nevery=int(nevery))
    try:
        res = driver.run(deck, v, lmp=lmp, cwd=folder, log=f"{tag}.log", timeout=3600)
    except driver.LmpError as e:
        raise SolidsCheckError(f"{tag}: LAMMPS failed (log {folder}/{tag}.log):\n{e}") from None
    except FileNotFoundError:
        raise SolidsCheckError(f"{lmp or driver.default_lmp()} not found: give --lmp PATH "
                               "(or set DMPVALVE_LMP)") from None
    out = dict(style=style, load_fnorm=fnorm, **min_stats(res.stdout))
    for key, tag_line in (("start", "SOLIDS_START"), ("static", "SOLIDS_STATIC")):
        out[key] = driver.summary(res.stdout, tag_line)
        if out[key] is None:
            raise SolidsCheckError(f"{tag}: no {tag_line} line in LAMMPS's output:\n"
                                   f"{res.stdout[-2000:]}")
    if nsteps:
        if not os.path.isfile(trace):
            raise SolidsCheckError(f"{tag}: the NVE run wrote no trace {trace}:\n"
                                   f"{res.stdout[-2000:]}")
        tr = np.loadtxt(trace, comments="#", ndmin=2)
        tr = tr[tr[:, 0] > 0]                # a step-0 row (some versions print one) repeats
        out["trace"] = (np.concatenate([[0.0], tr[:, 0] * dt]),
                        np.concatenate([[out["static"]["w"]], tr[:, 1]]))
    return out


def period(t, w, what="the body"):
    """The period of a ring-down w(t) that starts at its maximum: twice the mean spacing of
    its zero crossings (linearly interpolated; at least two, i.e. >= 3/4 period)."""
    s = np.sign(w)
    k = np.flatnonzero(s[:-1] * s[1:] < 0)
    if len(k) < 2:
        raise SolidsCheckError(f"{what}: the ring-down crossed zero {len(k)} times in "
                               f"{t[-1]:.4g} s (two needed): run it longer (RING_PERIODS)")
    tc = t[k] - w[k] * (t[k + 1] - t[k]) / (w[k + 1] - w[k])
    return 2.0 * (tc[-1] - tc[0]) / (len(tc) - 1)


def measure(name, preset, lmp=None, out=None, nve=True, q=None, q_factor=1.0, start="newton"):
    """Everything about one body at one preset (dict): the beam estimates, the linear
    lattice's deflection and omega1 (eigen), the harmonic lattice's static state (Newton),
    LAMMPS's static deflection (minimize from `start`: "newton", that state, or "rest") and,
    with nve, its ring-down omega1 (else None). q: the load (default load_q(name)), times
    q_factor."""
    if start not in MINIMIZE:
        raise SolidsCheckError(f"unknown start {start!r}: use one of {', '.join(MINIMIZE)}")
    t0 = time.time()
    b = body(name, preset)
    q = (load_q(name) if q is None else q) * q_factor
    th, lin = beam(b), linear(b, q)
    u_eq, res_eq = equilibrium(b, q, lin["u"])
    dt = DT_FACTOR / lin["omega_max"]
    nsteps = int(math.ceil(RING_PERIODS * 2 * math.pi / th["omega"] / dt)) if nve else 0
    nevery = max(1, int(nsteps / RING_PERIODS / SAMPLES_PER_PERIOD))
    depth = 10.0 ** round(-math.log10(lin["work"]))      # the deck's energies ~1 J
    folder = out or tempfile.mkdtemp(prefix="solids_check_")
    lm = run_lammps(b, q, folder, lmp=lmp, guess=u_eq if start == "newton" else None,
                    start=start, nsteps=nsteps, dt=dt, nevery=nevery, depth=depth)
    omega_lmp = 2 * math.pi / period(*lm["trace"], what=f"{preset} {name}") if nve else None
    s0, s1, fn = lm["start"], lm["static"], lm["load_fnorm"]
    zeta = modal_damping(b, lin["mode"], lin["omega"])
    return dict(body=name, preset=preset, dx=b["dx"], a=b["a"], K=b["K"], mass=b["mass"],
                L=b["L"], n=len(b["x"]), n_free=int(np.count_nonzero(~b["anchor"])),
                n_loaded=int(np.count_nonzero(b["loaded"])), q=q, force=q * b["a"],
                D=th["D"], mu=th["mu"], deflection_beam=q * th["w_per_q"],
                omega_beam=th["omega"], deflection_linear=lin["deflection"],
                deflection_newton=observe(b, u_eq), newton_residual=res_eq,
                omega_eigen=lin["omega"], omega_max=lin["omega_max"],
                gamma=b["gamma"], gamma_bond=b["gamma_bond"],
                zeta_viscous=zeta["viscous"], zeta_bond=zeta["bond"],
                deflection=s1["w"], omega_lammps=omega_lmp, dt=dt, nsteps=nsteps,
                start=dict(kind=start, deflection=s0["w"], fnorm_rel=s0["fnorm"] / fn),
                minimize=dict(style=lm["style"], stop=lm["stop"], iterations=lm["iterations"],
                              evaluations=lm["evaluations"], fnorm_rel=s1["fnorm"] / fn,
                              change=s1["w"] / s0["w"] - 1 if s0["w"] else None),
                seconds=time.time() - t0)


def omega(r):
    """A body's first frequency: LAMMPS's ring-down where it ran, else the eigen one."""
    return r["omega_lammps"] if r["omega_lammps"] is not None else r["omega_eigen"]


def ordered(presets):
    """The presets asked for, the reference added, coarse to fine; unknown ones refused."""
    bad = [p for p in presets if p not in PRESETS]
    if bad:
        raise SolidsCheckError(f"unknown preset(s) {bad}: use {', '.join(PRESETS)}")
    return sorted(set(presets) | {REFERENCE}, key=lambda p: -PRESETS[p])


def check(presets, lmp=None, out=None, nve_presets=DEFAULT_NVE, quiet=False):
    """measure() of both bodies at each preset and at the paper's (the reference), their
    files in out/PRESET (out: default a new temporary folder): {preset: {body: dict}},
    coarse to fine."""
    out = out or tempfile.mkdtemp(prefix="solids_check_")
    results = {}
    for preset in ordered(presets):
        results[preset] = {}
        for name in BODIES:
            folder = os.path.join(out, preset)
            r = measure(name, preset, lmp=lmp, out=folder, nve=preset in nve_presets)
            results[preset][name] = r
            if not quiet:
                om = "-" if r["omega_lammps"] is None else f"{r['omega_lammps']:.5g}"
                print(f"[solids_check] {preset:6s} {name:7s} n={r['n']:5d}: w = "
                      f"{r['deflection']:.5e} m (linear {r['deflection_linear']:.5e}), "
                      f"omega1 = {om} rad/s (eigen {r['omega_eigen']:.5g}), "
                      f"{r['nsteps']} NVE steps, {r['seconds']:.1f} s", flush=True)
    return results


def compare(presets, results=None, **how):
    """Each preset's relative error against the paper preset (measured when results is None;
    `how`: check()'s keywords): {preset: {body: {deflection, omega, omega_eigen}}}, omega
    being omega() of each side (LAMMPS's ring-down where it ran)."""
    results = results or check(presets, **how)
    ref = results[REFERENCE]
    err = {}
    for preset in ordered(presets):
        err[preset] = {}
        for name in BODIES:
            r, r0 = results[preset][name], ref[name]
            err[preset][name] = dict(deflection=r["deflection"] / r0["deflection"] - 1.0,
                                     omega=omega(r) / omega(r0) - 1.0,
                                     omega_eigen=r["omega_eigen"] / r0["omega_eigen"] - 1.0)
    return err


def table(results, errors):
    """The check as a markdown table: deflections (m) and first frequencies (rad/s) by
    LAMMPS, the linear lattice and beam theory, and the errors against the paper preset."""
    rows = ["| preset | body | n | w LAMMPS (m) | w linear (m) | w beam (m) | w vs paper | "
            "omega1 LAMMPS (rad/s) | omega1 eigen | omega1 beam | LAMMPS / eigen - 1 | "
            "omega1 vs paper | eigen vs paper | zeta1 viscous | zeta1 bond |", "|" + "---|" * 15]
    for preset, bodies in results.items():
        for name, r in bodies.items():
            e, ran = errors[preset][name], r["omega_lammps"] is not None
            om = f"{r['omega_lammps']:.5g}" if ran else "(not run)"
            le = f"{r['omega_lammps'] / r['omega_eigen'] - 1:+.2%}" if ran else ""
            rows.append(f"| {preset} | {name} | {r['n']} | {r['deflection']:.5e} | "
                        f"{r['deflection_linear']:.5e} | {r['deflection_beam']:.5e} | "
                        f"{e['deflection']:+.2%} | {om} | {r['omega_eigen']:.5g} | "
                        f"{r['omega_beam']:.5g} | {le} | {e['omega']:+.2%}"
                        f"{'' if ran else ' (eigen)'} | {e['omega_eigen']:+.2%} | "
                        f"{r['zeta_viscous']:.3g} | {r['zeta_bond']:.3g} |")
    return "\n".join(rows)


def parse_args(argv):
    ap = argparse.ArgumentParser(
        prog="geometry.solids_check",
        description="Solids-only check of the valve scene's LSM bodies (a leaflet, a flexible "
                    "strip) at each preset against the paper preset: static deflection under "
                    "a uniform load and first bending frequency, with LAMMPS (minimize, NVE "
                    "ring-down) and the harmonic lattice in Python (linear and Newton statics, "
                    "eigsh).")
    ap.add_argument("--presets", nargs="+", default=["tiny", "small", "medium"],
                    choices=list(PRESETS), help="presets to check (paper, the reference, is "
                    "always added); default tiny small medium")
    ap.add_argument("--nve-presets", nargs="*", default=list(DEFAULT_NVE),
                    choices=list(PRESETS), help="presets whose frequency LAMMPS measures by "
                    "the NVE ring-down (paper's: ~22 s); elsewhere the eigen frequency stands "
                    "in; default all")
    ap.add_argument("--lmp", default=None, help="the lmp binary (default DMPVALVE_LMP or lmp)")
    ap.add_argument("--out", default=None,
                    help="folder for the decks, data files, logs and traces (default: a new "
                         "temporary folder)")
    ap.add_argument("--json", default=None, help="also write the results into this file")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    return ap.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    t0 = time.time()
    out = args.out or tempfile.mkdtemp(prefix="solids_check_")
    try:
        results = check(args.presets, lmp=args.lmp, out=out, nve_presets=args.nve_presets,
                        quiet=args.quiet)
    except SolidsCheckError as e:
        print(f"geometry.solids_check: error: {e}", file=sys.stderr)
        return 2
    errors = compare(args.presets, results)
    print(table(results, errors))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(results=results, errors=errors), fh, indent=1)
    print(f"geometry.solids_check: files in {out} ({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
