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
