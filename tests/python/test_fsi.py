"""pair_style dmp/fsi: no-slip coupling, no penetration, momentum exchange."""
import os

import pytest

from conftest import ROOT, run_lmp, summary

DECKS = os.path.join(ROOT, "inputs", "validation")


def test_couette_between_solid_walls_matches_series(plugin_built, tmp_path):
    """Walls reach the fluid only through dmp/fsi: error falls with resolution and is
    below 2% at L/dx = 40, the accuracy dmp/sph reaches for Poiseuille."""
    errs = []
    for res in (10, 20, 40):
        s = summary(run_lmp(os.path.join(DECKS, "fsi_couette.in"),
                            dict(res=res, out=tmp_path)).stdout, "FSI_COUETTE")
        errs.append(s["max_err"])
    assert errs[0] > errs[1] > errs[2], errs
    assert errs[-1] < 0.02, errs


def test_couette_plain_coupling_slips(plugin_built, tmp_path):
    plain = summary(run_lmp(os.path.join(DECKS, "fsi_couette.in"),
                            dict(res=20, out=tmp_path, noslip="plain")).stdout, "FSI_COUETTE")
    mirror = summary(run_lmp(os.path.join(DECKS, "fsi_couette.in"),
                             dict(res=20, out=tmp_path, noslip="mirror")).stdout, "FSI_COUETTE")
    assert plain["max_err"] > 2 * mirror["max_err"]


@pytest.mark.parametrize("noslip", ["mirror", "plain"])
def test_momentum_of_fluid_plus_free_body_is_conserved(plugin_built, tmp_path, noslip):
    s = summary(run_lmp(os.path.join(DECKS, "fsi_box.in"),
                        dict(g=0, out=tmp_path, noslip=noslip)).stdout, "FSI_BOX")
    assert s["steps"] == 4000
    assert s["momentum_drift"] < 1e-13, s
    assert s["crossed_max"] == 0


def test_fluid_driven_against_the_body_never_enters_it(plugin_built, tmp_path):
    s = summary(run_lmp(os.path.join(DECKS, "fsi_box.in"),
                        dict(g=200, steps=8000, every=200, out=tmp_path)).stdout, "FSI_BOX")
    assert s["frames"] == 41
    assert s["crossed_max"] == 0, s


def test_fsi_bad_coefficients_are_named(plugin_built, tmp_path):
    deck = tmp_path / "in.bad"
    deck.write_text(f"include {ROOT}/inputs/include/dmpvalve.in\nunits si\ndimension 2\n"
                    "region b block 0 1e-3 0 1e-3 -1e-4 1e-4 units box\ncreate_box 2 b\n"
                    f"include {ROOT}/inputs/include/sph_state.in\n"
                    "pair_style dmp/fsi\npair_coeff 1 2 1e-4 -1e-4 0.0035 2.5e-4\n")
    res = run_lmp(str(deck), check=False)
    assert res.returncode != 0
    assert "pair_coeff 1 2 for dmp/fsi: rstar = -0.0001 must be > 0" in res.stdout


def _listed_pairs(tmp_path, mu, name):
    """Pairs in dmp/fsi's neighbour list for one solid type on a periodic 10 x 10 square
    lattice of spacing dx = 1e-4 m: repulsion cutoff 2^(1/6) r* = 1.05 dx, support h = 3 dx,
    skin 0.1 dx; the viscous term, where mu > 0, reads d_rho."""
    deck = tmp_path / f"in.{name}"
    rstar = 1.05e-4 / 2 ** (1 / 6)
    deck.write_text(f"include {ROOT}/inputs/include/dmpvalve.in\nunits si\ndimension 2\n"
                    "boundary p p p\nlattice sq 1e-4\n"
                    "region b block 0 10 0 10 -0.5 0.5\ncreate_box 1 b\n"
                    f"include {ROOT}/inputs/include/sph_state.in\n"
                    "create_atoms 1 box\nmass 1 1e-5\nset group all d_rho 1000\n"
                    "neighbor 1e-5 bin\n"
                    f"pair_style dmp/fsi\npair_coeff 1 1 1e-4 {rstar!r} {mu} 3e-4\n"
                    "run 0\n")
    out = run_lmp(str(deck)).stdout
    return int(out.split("Total # of neighbors =")[1].split()[0])


def test_a_pair_without_viscosity_lists_only_its_repulsion_range(plugin_built, tmp_path):
    """With mu = 0 (the valve's solid-solid contact) the pair is the repulsion alone, so its
    cutoff is 2^(1/6) r*: the four nearest lattice neighbours (two per atom in a half
    list), not the pairs out to h that would only be visited for a zero force. With mu > 0
    the cutoff is h: every pair within 3.1 dx (lattice vectors (a, b) with a^2 + b^2 <=
    9.61, half of them)."""
    assert _listed_pairs(tmp_path, 0.0, "contact") == 2 * 100
    within_h = sum(1 for a in range(-3, 4) for b in range(-3, 4)
                   if 0 < a * a + b * b <= 3.1 ** 2)
    assert _listed_pairs(tmp_path, 0.0035, "viscous") == within_h // 2 * 100
