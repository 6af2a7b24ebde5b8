"""Growth of the acoustic instability of dmp/sph + fix dmp/sph, measured and predicted.

  /usr/bin/python3 -m bench.fluid_stability [--preset tiny|small] [--cfl 0.0625,0.1]
      [--variants box,box-halfstep,channel-mirror,...] [--time 0.3] [--csv FILE]
  /usr/bin/python3 -m bench.fluid_stability --theory-only [--preset tiny]

Each variant is a small 2D deck at the valve's fluid (dx of the preset, h = 2.5 dx, c0 =
10 m/s, mu = 0.0035 Pa s, rho0 = 1056 kg/m^3) started from a lattice with small random
displacements and velocities, no forcing: a periodic box, or a channel between three
layers of stationary wall particles (noslip mirror or plain), with fix dmp/sph's density
rule (predict, halfstep, ab2), the core, or sticky particles (dmp/lj42, the valve's 10%).
Every run is one LAMMPS process on one rank. A variant's growth rate sigma (1/s) is the
slope of ln sqrt(KE) over the second half of the run (or up to where the fix's check
stopped it, or to where its density deviation first passes 1%, the end of the linear
growth); sigma > 0 grows, with e-folding time 1/sigma. 'k dx' is the wavenumber of the
strongest wave of the box's density at the end.

The theory (doc/fix_dmp_sph.md, "Acoustic stability"): the scheme as the fix integrates
it, linearised about the fluid at rest on its lattice, one plane wave at a time (the
Tait pressure c0^2 d rho, the continuity and Morris's viscosity with the kernel's lattice
sums, the force at force time from the density the fix hands to the pair style and the
velocity estimate v + dt f/m): the amplification matrix of one step, its largest
eigenvalue g over the Brillouin zone, sigma = ln|g|/dt, and the largest cfl with sigma <= 0.
The last line printed is 'FLUID_STABILITY key=value ...' (the table's worst row).
"""
import argparse
import csv
import math
import os
import sys
import tempfile

import numpy as np

from dmpvalve import lmp
from dmpvalve.paths import ROOT

PRESETS = {"tiny": 8e-4, "small": 4e-4, "medium": 2e-4, "paper": 1e-4}
FLUID = {"hfac": 2.5, "c0": 10.0, "mu": 0.0035, "rho0": 1056.0}

# what each variant changes from the periodic box with fix dmp/sph's defaults
VARIANTS = {
    "box": {},
    "box-halfstep": {"density": "halfstep"},
    # fix dmp/sph's Adams-Bashforth density predictor, the remedy
    "box-ab2": {"density": "ab2"},
    "channel-ab2": {"geometry": "channel", "noslip": "mirror", "density": "ab2"},
    "box-core": {"core": "0.1"},
    "box-sticky": {"sticky": 0.1},
    "channel-mirror": {"geometry": "channel", "noslip": "mirror"},
    "channel-plain": {"geometry": "channel", "noslip": "plain"},
}
BASE = {"geometry": "box", "noslip": "mirror", "density": "predict", "core": "no",
        "sticky": 0.0}


# ---------------------------------------------------------------------------------------
# The linear analysis
# ---------------------------------------------------------------------------------------

def lattice_modes(hfac=2.5, nk=61, box=None):
    """The plane waves k (in 1/dx, over the irreducible eighth of the square lattice's
    Brillouin zone; box = n: only those a periodic box of n x n particles holds) with k_eff dx = |sum_j m_j sin(k.r_ij) (-F_ij) r_ij| / (rho0 dx) (the
    wavenumber the SPH pressure gradient and continuity sums give) and the viscous factor
    lam dx^2 = -2 sum_j F_ij (1 - cos k.r_ij) dx^4 (Morris's term: a rate nu lam);
    F = (1/r) dW/dr of the Lucy kernel with support hfac dx, lattice spacing 1."""
    n = int(math.ceil(hfac))
    ij = np.array([(i, j) for i in range(-n, n + 1) for j in range(-n, n + 1)], float)
    r = np.hypot(ij[:, 0], ij[:, 1])
    keep = (r > 0) & (r < hfac)
    ij, r = ij[keep], r[keep]
    F = -60.0 / (math.pi * hfac ** 6) * (hfac - r) ** 2
    ks = (2 * math.pi / box * np.arange(box // 2 + 1) if box else np.linspace(0, math.pi, nk))
    kx, ky = np.meshgrid(ks, ks)
    sel = ky <= kx
    k = np.stack([kx[sel], ky[sel]], 1)
    phase = k @ ij.T
    G = (np.sin(phase) * -F) @ ij
    keff = np.hypot(G[:, 0], G[:, 1])
    lam = (-2.0 * F * (1.0 - np.cos(phase))).sum(1)
    # k = 0 is the uniform state (a Jordan block at g = 1, whose eigenvalues the solver
    # returns as 1 +- 1e-8): nothing there can grow
    moving = lam > 1e-12
    return k[moving], keff[moving], lam[moving]


def step_matrices(tau, lam, density="predict"):
    """One step of fix dmp/sph on the linear acoustic wave, a matrix per mode (tau =
    c0 k_eff dt, lam = nu lam dt, arrays). State [u, r, f, d, d_prev]: the velocity, the
    density (both scaled), the force and density rate of the last force call (times dt)
    and the rate before it. At force time the pair style sees the density r_f the fix has
    set and the velocity estimate u + f (v + dt f/m); it returns f' = -i tau r_f - lam u_f
    and d' = -i tau u_f. predict: r_f = r + d, r' = r + (d + d')/2; halfstep (LAMMPS's fix
    sph): r_f = r + d/2, r' = r_f + d'/2; ab2: r_f = r + 3/2 d - 1/2 d_prev (the
    Adams-Bashforth predictor), r' as predict. Velocity Verlet: u' = u + (f + f')/2."""
    tau = np.atleast_1d(np.asarray(tau, float))
    lam = np.broadcast_to(np.asarray(lam, float), tau.shape)
    M = np.zeros(tau.shape + (5, 5), complex)
    for col in range(5):
        u, r, f, d, dp = (np.full(tau.shape, 1.0 + 0j) if c == col else 0.0
                          for c in range(5))
        if density == "halfstep":
            rf = r + 0.5 * d
        elif density == "ab2":
            rf = r + 1.5 * d - 0.5 * dp
        elif density == "predict":
            rf = r + d
        else:
            raise ValueError(f"density rule '{density}' is not predict, halfstep or ab2")
        uf = u + f
        fn = -1j * tau * rf - lam * uf
        dn = -1j * tau * uf
        rn = rf + 0.5 * dn if density == "halfstep" else r + 0.5 * (d + dn)
        new = (u + 0.5 * f + 0.5 * fn, rn, fn, dn, d)
        for row, val in enumerate(new):
            M[..., row, col] = val
    return M


def predicted_rate(cfl, dx, density="predict", modes=None, c0=FLUID["c0"],
                   mu=FLUID["mu"], rho0=FLUID["rho0"], hfac=FLUID["hfac"]):
    """(sigma in 1/s, k dx of the fastest mode) of the lattice's fastest-growing wave at
    dt = cfl h/c0."""
    k, keff, lam = modes if modes is not None else lattice_modes(hfac)
    dt = cfl * hfac * dx / c0
    g = np.abs(np.linalg.eigvals(step_matrices(c0 * keff / dx * dt,
                                               mu / rho0 * lam / dx ** 2 * dt,
                                               density))).max(1)
    i = int(np.argmax(g))
    # |g| = 1 to round-off is neutral (the density checkerboard k = (pi, 0), which neither
    # the pressure nor the continuity sums see, keeps g = 1 exactly)
    return (math.log(g[i]) if g[i] > 1 + 1e-12 else 0.0) / dt, k[i]


def stable_cfl(dx, density="predict", lo=1e-4, hi=0.5, modes=None, **fluid):
    """The largest cfl at which no lattice wave grows (bisection to 1e-4 of it; lo if even lo
    grows)."""
    modes = modes if modes is not None else lattice_modes(fluid.get("hfac", FLUID["hfac"]))
    if predicted_rate(lo, dx, density, modes, **fluid)[0] > 0:
        return lo
    while hi - lo > 1e-4 * lo:
        mid = 0.5 * (lo + hi)
        if predicted_rate(mid, dx, density, modes, **fluid)[0] > 0:
            hi = mid
        else:
            lo = mid
    return lo


# ---------------------------------------------------------------------------------------
# The decks
# ---------------------------------------------------------------------------------------

def deck(spec, dx, cfl, time, n=24, U=1e-3, seed=4928, every=None, dump="end.dump"):
    """The deck text of one variant (spec: BASE updated by a VARIANTS entry); the fluid's
    x, y and density at the end go to `dump`."""
    fl = FLUID
    h = fl["hfac"] * dx
    dt = cfl * h / fl["c0"]
    steps = max(1, int(round(time / dt)))
    every = every or max(1, steps // 1000)
    channel = spec["geometry"] == "channel"
    ylo, yhi = (-3 * dx, (n + 3) * dx) if channel else (0.0, n * dx)
    sticky = float(spec["sticky"])
    sph = f"dmp/sph noslip {spec['noslip']} core {spec['core']}"
    if sticky > 0:
        pair = (f"pair_style hybrid/overlay {sph} dmp/lj42 3.0\n"
                f"pair_coeff * * dmp/sph {fl['rho0']} {fl['c0']} {fl['mu']} {h}\n"
                # the valve's sticky pair: eps = 1e-6 J scaled by (dx/1e-4)^2, r* = dx
                f"pair_coeff 2 2 dmp/lj42 {1e-6 * (dx / 1e-4) ** 2} {dx}\n")
    else:
        pair = (f"pair_style {sph}\n"
                f"pair_coeff * * {fl['rho0']} {fl['c0']} {fl['mu']} {h}\n")
    if channel:
        atoms = (f"region fluidreg block INF INF 0 {n * dx} INF INF units box\n"
                 f"region wallreg block INF INF 0 {n * dx} INF INF units box side out\n"
                 "create_atoms 1 region fluidreg\ncreate_atoms 3 region wallreg\n")
        walls = f"fix walls wall dmp/sph stationary density {spec['density']}\n"
        exclude = " exclude type 3 3"
    else:
        atoms, walls, exclude = "create_atoms 1 box\n", "", ""
    sticky_set = (f"set type 1 type/fraction 2 {sticky} {seed + 1}\n" if sticky > 0 else "")
    temp = fl["rho0"] * dx * dx * U ** 2 / (2 * 1.380649e-23)
    return f"""include {ROOT}/inputs/include/dmpvalve.in
units si
dimension 2
boundary p {'f' if channel else 'p'} p
atom_style atomic
atom_modify map array
region box block 0 {n * dx} {ylo} {yhi} {-0.5 * dx} {0.5 * dx} units box
create_box 3 box
lattice sq {dx} origin 0.5 0.5 0.0
{atoms}include {ROOT}/inputs/include/sph_state.in
{sticky_set}group fluid type 1 2
group wall type 3
mass * {fl['rho0'] * dx * dx}
set group all d_rho {fl['rho0']}
displace_atoms fluid random {0.1 * dx} {0.1 * dx} 0 {seed} units box
velocity fluid create {temp} {seed} dist gaussian mom yes loop geom
{pair}neighbor {0.2 * h} bin
neigh_modify every 1 delay 0 check yes{exclude}
fix integrate fluid dmp/sph density {spec['density']} dtlimit warn
{walls}fix 2d fluid enforce2d
timestep {dt}
compute ke fluid ke
compute rho fluid property/atom d_rho
variable dev atom abs(c_rho/{fl['rho0']}-1)
compute dmax fluid reduce max v_dev
thermo_style custom step time c_ke c_dmax
thermo_modify norm no format float %.10g
thermo {every}
run {steps}
write_dump fluid custom {dump} x y d_rho modify format float %.12g
"""


def thermo_rows(text):
    """(t, KE, max density deviation) rows of the run's thermo output."""
    rows, on = [], False
    for line in text.splitlines():
        parts = line.split()
        if parts[:4] == ["Step", "Time", "c_ke", "c_dmax"]:
            on, rows = True, []
            continue
        if on:
            try:
                rows.append(tuple(float(p) for p in parts[1:4]))
            except ValueError:
                on = len(parts) == 0 or not parts[0].startswith("Loop")
                on = False if parts and parts[0] in ("Loop", "ERROR:", "ERROR") else on
    return np.array([r for r in rows if len(r) == 3 and all(map(math.isfinite, r))])


# a density deviation beyond this is no longer the linear growth the rate measures
SATURATED = 0.01


def growth(series):
    """(sigma 1/s, amplitude end / start, largest density deviation) of a thermo series:
    sigma is the least-squares slope of ln sqrt(KE) over the second half of the run, or of
    its part before the density deviation first passes SATURATED (unless it does so in the
    run's first 5%)."""
    t, ke, dev = series[:, 0], series[:, 1], series[:, 2]
    over = np.nonzero(dev > SATURATED)[0]
    t_end = t[over[0]] if len(over) else t[-1]
    if t_end < 0.05 * t[-1]:    # there from the start (the sticky particles' own clusters)
        t_end = t[-1]
    window = (t >= 0.5 * t_end) & (t <= t_end)
    amp = 0.5 * np.log(np.maximum(ke, 1e-300))
    slope = (np.polyfit(t[window], amp[window], 1)[0] if window.sum() > 2 else float("nan"))
    return slope, math.exp(amp[-1] - amp[0]), float(dev.max())


# what LAMMPS says when the fluid blew up (fix dmp/sph's check, dmp/sph's density test)
BLOW_UP = ("The integration is unstable", "has density", "not finite", "Lost atoms")


def density_peak(dump, dx, n):
    """|k| dx of the strongest wave in the density at the end of a box run: each particle's
    rho - rho0 on the lattice site nearest to it, a 2D FFT, the peak's wavenumber."""
    with open(dump) as fh:
        lines = fh.read().split("ITEM: ATOMS")[-1].splitlines()[1:]
    xyr = np.array([[float(v) for v in ln.split()] for ln in lines if ln.strip()])
    ij = np.mod(np.rint(xyr[:, :2] / dx - 0.5).astype(int), n)
    grid = np.zeros((n, n))
    grid[ij[:, 0], ij[:, 1]] = xyr[:, 2] - FLUID["rho0"]
    power = np.abs(np.fft.fft2(grid)) ** 2
    power[0, 0] = 0.0
    a, b = np.unravel_index(int(np.argmax(power)), power.shape)
    k = 2 * math.pi / n * np.array([min(a, n - a), min(b, n - b)])
    return float(np.hypot(*k))


def run_variant(name, dx, cfl, time, workdir, n=24, U=1e-3, seed=4928):
    """One run; a dict row of the table."""
    spec = dict(BASE, **VARIANTS[name])
    path = os.path.join(workdir, f"in.{name}")
    dump = os.path.join(workdir, f"{name}.dump")
    if os.path.exists(dump):
        os.remove(dump)
    with open(path, "w") as fh:
        fh.write(deck(spec, dx, cfl, time, n=n, U=U, seed=seed, dump=dump))
    res = lmp.run(path, cwd=workdir, check=False)
    series = thermo_rows(res.stdout)
    blew_up = res.returncode != 0 and any(word in res.stdout for word in BLOW_UP)
    if len(series) < 4 and not blew_up:
        raise lmp.LmpError(lmp.failure(["lmp", "-in", path], res.returncode, res.stdout,
                                       res.stderr))
    if len(series) < 4:    # gone within a few rows: faster than the rows can say
        series = np.array([[0.0, 1.0, 0.0], [1e-300, 1.0, float("inf")]])
        sigma, ratio, dev = float("inf"), float("inf"), float("inf")
    else:
        sigma, ratio, dev = growth(series)
    return {"variant": name, "dx": dx, "cfl": cfl, "dt": cfl * FLUID["hfac"] * dx / FLUID["c0"],
            "t_end": series[-1, 0], "stopped": int(res.returncode != 0),
            "sigma": sigma, "efold": (1.0 / sigma if sigma > 0 else float("inf")),
            "amp_ratio": ratio, "max_dev": dev,
            "k_peak": (density_peak(dump, dx, n) if spec["geometry"] == "box"
                       and os.path.exists(dump) else float("nan"))}


def parse_list(text, cast=str):
    return [cast(x) for x in text.split(",") if x.strip()]


def table(rows):
    head = (f"{'variant':16s} {'dx':>7s} {'cfl':>7s} {'t_end':>6s} {'sigma 1/s':>10s} "
            f"{'e-fold s':>9s} {'amp ratio':>10s} {'max dev':>9s} {'theory':>8s} {'k dx':>5s}")
    lines = [head]
    for r in rows:
        theory = r.get("sigma_theory", float("nan"))
        lines.append(f"{r['variant']:16s} {r['dx']:7.1e} {r['cfl']:7.4f} {r['t_end']:6.3f} "
                     f"{r['sigma']:10.2f} {r['efold']:9.3g} {r['amp_ratio']:10.3g} "
                     f"{r['max_dev']:9.2e} {theory:8.2f} {r['k_peak']:5.2f}"
                     + ("  stopped" if r["stopped"] else ""))
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", choices=sorted(PRESETS), default="tiny",
                    help="the valve preset whose dx the decks take [tiny]")
    ap.add_argument("--dx", type=float, help="particle spacing (m), instead of --preset")
    ap.add_argument("--cfl", default="0.0625,0.1", help="comma list of dt c0/h [0.0625,0.1]")
    ap.add_argument("--variants", default="box",
                    help=f"comma list of {', '.join(VARIANTS)} [box]")
    ap.add_argument("--time", type=float, default=0.3, help="simulated time (s) [0.3]")
    ap.add_argument("--n", type=int, default=24, help="particles across the box [24]")
    ap.add_argument("--U", type=float, default=1e-3, help="initial random speed (m/s) [1e-3]")
    ap.add_argument("--seed", type=int, default=4928)
    ap.add_argument("--csv", help="write the table here")
    ap.add_argument("--theory-only", action="store_true",
                    help="print the linear analysis only (no LAMMPS)")
    args = ap.parse_args(argv)
    dx = args.dx or PRESETS[args.preset]
    try:
        cfls = parse_list(args.cfl, float)
    except ValueError:
        ap.error(f"--cfl {args.cfl}: give numbers separated by commas, e.g. 0.0625,0.1")
    names = parse_list(args.variants)
    bad = [v for v in names if v not in VARIANTS]
    if bad:
        ap.error(f"--variants: unknown {', '.join(bad)}; the variants are {', '.join(VARIANTS)}")
    if args.n < 8 or args.time <= 0 or not cfls or min(cfls) <= 0:
        ap.error("--n must be >= 8, --time > 0 and every --cfl > 0")

    modes = lattice_modes(FLUID["hfac"])
    fastest = predicted_rate(max(cfls), dx, "predict", modes)[1]
    print(f"theory: the fastest wave of 'predict' at cfl {max(cfls)} has k dx = "
          f"({fastest[0]:.2f}, {fastest[1]:.2f}), |k| dx = {np.hypot(*fastest):.2f}")
    print(f"theory at dx = {dx:g} m: largest stable cfl "
          + ", ".join(f"{d} {stable_cfl(dx, d, modes=modes):.4f}"
                      for d in ("predict", "halfstep", "ab2")), flush=True)
    if args.theory_only:
        for c in cfls:
            line = ", ".join(f"{d} {predicted_rate(c, dx, d, modes)[0]:.2f}"
                             for d in ("predict", "halfstep", "ab2"))
            print(f"  cfl {c}: sigma (1/s) {line}")
        return 0

    # the theory column: the waves the box holds (the channel's are another set)
    box_modes = lattice_modes(FLUID["hfac"], box=args.n)
    rows = []
    with tempfile.TemporaryDirectory(prefix="fluid_stability.") as work:
        for i, name in enumerate(names):
            for c in cfls:
                print(f"[{len(rows) + 1}/{len(names) * len(cfls)}] {name} cfl {c}",
                      file=sys.stderr, flush=True)
                try:
                    row = run_variant(name, dx, c, args.time, work, args.n, args.U, args.seed)
                except lmp.LmpError as err:
                    sys.exit(f"fluid_stability: variant {name} at cfl {c} did not run:\n{err}")
                spec = dict(BASE, **VARIANTS[name])
                row["sigma_theory"] = (predicted_rate(c, dx, spec["density"], box_modes)[0]
                                       if spec["geometry"] == "box" else float("nan"))
                rows.append(row)
    print(table(rows))
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    worst = max(rows, key=lambda r: r["sigma"])
    print("FLUID_STABILITY " + " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                         for k, v in worst.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
