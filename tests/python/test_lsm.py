"""Lattice Spring Model bodies: the cantilever deck against continuum beam theory."""
import os

from conftest import ROOT, run_lmp, summary


def test_cantilever_deflection_and_frequency(plugin_built, tmp_path):
    """Triangular spring lattice, E = 2k/sqrt(3) with k = 2K (bond_style harmonic's K):
    static tip deflection and first bending frequency within 10% of Euler-Bernoulli."""
    s = summary(run_lmp(os.path.join(ROOT, "inputs", "validation", "lsm_cantilever.in"),
                        dict(out=tmp_path)).stdout, "LSM_CANTILEVER")
    assert s["err_deflection"] < 0.10, s
    assert s["err_omega"] < 0.10, s
    # a wrong spring convention (k = K instead of 2K) would be off by a factor 2 or sqrt(2)
    assert 0.9 < s["deflection"] / s["deflection_ref"] < 1.1
