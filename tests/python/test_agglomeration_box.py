"""examples/agglomeration_box: agglomerates grow with the 4-2 strength eps."""
import os

from conftest import ROOT, run_lmp, summary

DECK = os.path.join(ROOT, "examples", "agglomeration_box", "agglomeration_box.in")
EPS = (1e-16, 1e-8, 1e-6, 1e-5)


def test_mean_cluster_size_grows_with_eps(plugin_built, tmp_path):
    sizes = {}
    for eps in EPS:
        s = summary(run_lmp(DECK, dict(eps=eps), cwd=tmp_path).stdout, "AGGLOMERATION")
        assert s["sticky"] == 144 and s["time"] > 0.0099
        sizes[eps] = s
    means = [sizes[e]["mean_size"] for e in EPS]
    # ~1 at the smallest eps (a pair the shear brings within the cutoff may count
    # for a moment), still ~1 at 1e-8, then growing with eps
    assert means[0] < 1.05 and means[1] < 1.1, means
    assert means[2] > 2 * means[1], means
    assert means[3] > means[2], means
    assert sizes[EPS[-1]]["largest"] > 4 * sizes[EPS[0]]["largest"]


def test_sticky_wall_option_makes_particles_adhere(plugin_built, tmp_path):
    """The in-vitro variant: sticky particles that also attract the solid collect on it."""
    base = dict(eps=1e-6, obstacle="yes")
    off = summary(run_lmp(DECK, base, cwd=tmp_path).stdout, "AGGLOMERATION")
    on = summary(run_lmp(DECK, dict(base, eps_wall=1e-6), cwd=tmp_path).stdout, "AGGLOMERATION")
    assert off["eps_wall"] == 0.0 and on["eps_wall"] == 1e-6
    assert on["adhered"] >= 2 * max(off["adhered"], 1), (off, on)
