"""Throughput of pair_style dmp/lj42 against LAMMPS's mie/cut 4 2, and the cost of
combining dmp/sph with dmp/lj42 through pair_style hybrid/overlay.

  /usr/bin/python3 -m bench.lj42_throughput [--n 200] [--steps 400] [--repeats 3]

Part 1: a 2D box of n x n particles (perturbed lattice, spacing sqrt(2) r*, the 4-2
minimum), fix nve, the same trajectory with each style; compared on LAMMPS's Pair time.
Part 2: the agglomeration box scene (examples/agglomeration_box) at a larger size with
pair_style dmp/sph alone, hybrid/overlay dmp/sph dmp/lj42, and dmp/lj42 alone on the
sticky particles: the overlay overhead beyond the sum of its parts bounds what a fused
style could save. The last line is key=value pairs.
"""
import argparse
import os
import sys
import tempfile

from dmpvalve.paths import ROOT
from dmpvalve import lmp


def lmp_pair_time(deck_text, workdir):
    """(loop time, Pair time, steps, atoms) of a deck's run on one rank."""
    path = os.path.join(workdir, "in.bench")
    with open(path, "w") as fh:
        fh.write(deck_text)
    out = lmp.run(path, cwd=workdir, check=False)
    if out.returncode != 0:
        sys.exit(f"lmp failed:\n{out.stdout[-2000:]}")
    run = lmp.parse_log(out.stdout)[-1]
    return run["loop"], run["t_pair"], run["steps"], run["atoms"]


def lj_deck(style, n, steps):
    rs, eps = 1e-4, 1e-6
    a = 2 ** 0.5 * rs
    if style == "dmp/lj42":
        pair = f"pair_style dmp/lj42 3.0\npair_coeff * * {eps} {rs}\n"
    else:
        pair = f"pair_style mie/cut {3 * rs}\npair_coeff * * {eps} {rs} 4.0 2.0\n"
    return f"""include {ROOT}/inputs/include/dmpvalve.in
units si
dimension 2
boundary p p p
atom_style atomic
region b block 0 {n * a} 0 {n * a} {-0.5 * a} {0.5 * a} units box
create_box 1 b
lattice sq {a} origin 0.5 0.5 0.0
create_atoms 1 box
displace_atoms all random {0.05 * a} {0.05 * a} 0 917 units box
mass 1 1.056e-5
{pair}neighbor {0.3 * rs} bin
fix 1 all nve
fix 2 all enforce2d
timestep 1e-6
thermo {steps}
run {steps}
"""


def sticky_deck(mode, n, steps):
    """The agglomeration box; mode: sph, overlay, lj42 (lj42 on the sticky particles alone)."""
    deck = open(os.path.join(ROOT, "examples", "agglomeration_box", "agglomeration_box.in")).read()
    head = deck.split("pair_style hybrid/overlay")[0]
    body = {
        "sph": "pair_style dmp/sph\npair_coeff * * ${rho0} ${c0} ${mu} ${h}\n",
        "overlay": "pair_style hybrid/overlay dmp/sph dmp/lj42 3.0\n"
                   "pair_coeff * * dmp/sph ${rho0} ${c0} ${mu} ${h}\n"
                   "pair_coeff 2 2 dmp/lj42 ${eps} ${rstar}\n",
        "lj42": "pair_style dmp/lj42 3.0\npair_coeff * * 0.0 ${rstar}\n"
                "pair_coeff 2 2 ${eps} ${rstar}\nneigh_modify exclude type 1 1\n"
                "neigh_modify exclude type 1 2\n",
    }[mode]
    integrate = ("fix integrate fluid dmp/sph\n" if mode != "lj42" else
                 "fix integrate fluid nve\n")
    return (f"variable n index {n}\nvariable steps index {steps}\n" + head + body +
            "neighbor $(0.2*v_h) bin\nneigh_modify every 1 delay 0 check yes\n" + integrate +
            "fix 2d fluid enforce2d\ntimestep 1e-6\nthermo ${steps}\nrun ${steps}\n")


def best(fn, repeats):
    runs = [fn() for _ in range(repeats)]
    return min(runs, key=lambda r: r[1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="particles per side, part 1")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--sticky-n", type=int, default=150, help="particles per side, part 2")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    res = {}
    with tempfile.TemporaryDirectory() as tmp:
        for style in ("dmp/lj42", "mie/cut"):
            print(f"[lj42 bench] {style}: {a.n}x{a.n} particles, {a.steps} steps", flush=True)
            loop, pair, steps, atoms = best(lambda: lmp_pair_time(lj_deck(style, a.n, a.steps),
                                                                  tmp), a.repeats)
            res[style] = dict(loop=loop, pair=pair, mps=atoms * steps / pair / 1e6)
            print(f"  pair {pair:.3f} s of {loop:.3f} s: {res[style]['mps']:.2f} M pair-particle-steps/s")
        for mode in ("sph", "overlay", "lj42"):
            print(f"[lj42 bench] sticky box, {mode}: {a.sticky_n}^2 particles", flush=True)
            loop, pair, steps, atoms = best(
                lambda: lmp_pair_time(sticky_deck(mode, a.sticky_n, a.steps), tmp), a.repeats)
            res[mode] = dict(loop=loop, pair=pair)
            print(f"  pair {pair:.3f} s, loop {loop:.3f} s")
    ratio = res["dmp/lj42"]["mps"] / res["mie/cut"]["mps"]
    overhead = res["overlay"]["pair"] - res["sph"]["pair"] - res["lj42"]["pair"]
    print(f"dmp/lj42 vs mie/cut 4 2 pair throughput: {ratio:.2f}x")
    print(f"hybrid/overlay pair time {res['overlay']['pair']:.3f} s = dmp/sph "
          f"{res['sph']['pair']:.3f} + dmp/lj42 {res['lj42']['pair']:.3f} + overhead "
          f"{overhead:.3f} s ({overhead / res['overlay']['pair']:.1%} of it)")
    print(f"ratio_lj42_miecut={ratio:.3f} mps_lj42={res['dmp/lj42']['mps']:.3f} "
          f"mps_miecut={res['mie/cut']['mps']:.3f} overlay_pair_s={res['overlay']['pair']:.4f} "
          f"sph_pair_s={res['sph']['pair']:.4f} lj42_pair_s={res['lj42']['pair']:.4f} "
          f"overlay_overhead_frac={overhead / res['overlay']['pair']:.4f}")


if __name__ == "__main__":
    main()
