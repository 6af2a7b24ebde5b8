"""Lattice Spring Model bodies: the cantilever deck against continuum beam theory."""
import os

from conftest import run_lmp, summary
from dmpvalve.paths import VALIDATION_DECKS


def test_cantilever_deflection_and_frequency(plugin_built, tmp_path):
    """Triangular spring lattice, E = 2k/sqrt(3) with k = 2K (bond_style harmonic's K):
    static tip deflection and first bending frequency against Euler-Bernoulli, as measured
    (README, doc/lsm.md): 2.2% and 0.47%. A wrong spring convention (k = K instead of 2K)
    would be off by a factor 2 or sqrt(2)."""
    s = summary(run_lmp(os.path.join(VALIDATION_DECKS, "lsm_cantilever.in"),
                        dict(out=tmp_path)).stdout, "LSM_CANTILEVER")
    assert 0.015 < s["err_deflection"] < 0.025, s
    assert s["deflection"] < s["deflection_ref"], s     # the lattice is a little stiffer
    assert s["err_omega"] < 0.006, s
