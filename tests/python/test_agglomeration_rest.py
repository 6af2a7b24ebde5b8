"""bench.agglomeration_rest: sticky particles in the valve with the fluid at rest. Started
inside the 4-2 reach (2 dx apart, the previous draw) they clump within milliseconds at the
paper's eps; started beyond it (the scene's default, sqrt(10) dx) nothing moves them, and the
agglomerates stay those of the eps = 1e-16 reference (doc/agglomeration.md)."""
import csv
import os

import pytest


@pytest.fixture(scope="module")
def rest_study(plugin_built, tmp_path_factory):
    from bench import agglomeration_rest as ar
    out = tmp_path_factory.mktemp("rest")
    args = ["--preset", "tiny", "--spacings", "2", "3", "--eps", "1e-16", "1e-6", "--time",
            "0.02", "--nframes", "5", "--out", str(out)]
    ar.main(args)
    with open(out / "rest.csv") as fh:
        rows = {(float(r["spacing"]), float(r["eps"])): r for r in csv.DictReader(fh)}
    return out, args, rows


def test_close_start_clumps_at_rest_and_spaced_start_does_not(rest_study):
    _, _, rows = rest_study
    close, spaced = rows[(2.0, 1e-6)], rows[(3.0, 1e-6)]
    # 2 dx apart: ~2.4 partners within 3 r* each at t = 0, pulled together at once
    assert close["draw"] == "separated" and float(close["partners"]) > 1.0
    assert float(close["mean_end"]) > 2.0 and close["at_rest_quiet"] == "False"
    assert float(close["t_grown"]) < 0.01
    # sqrt(10) dx apart: no partner within reach, the reference's mean size to the digit
    assert spaced["draw"] == "spaced" and float(spaced["partners"]) == 0.0
    assert float(spaced["closest_dx"]) == pytest.approx(10 ** 0.5, rel=1e-4)   # dump digits
    assert float(spaced["mean_end"]) == float(rows[(3.0, 1e-16)]["mean_end"]) == 1.0
    assert spaced["at_rest_quiet"] == "True"


def test_rest_outputs_and_reuse(rest_study):
    from bench import agglomeration_rest as ar
    out, args, _ = rest_study
    md = open(out / "rest.md").read()
    assert "| spaced (3 dx) | 3.16 | 0.00 | 1e-06 |" in md
    assert os.path.getsize(out / "rest.png") > 1000
    log = out / "sp3-eps1e-06" / "log.lammps"
    before = os.path.getmtime(log)
    ar.main(args)
    assert os.path.getmtime(log) == before
