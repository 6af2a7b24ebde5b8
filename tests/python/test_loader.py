"""The plugin loader (inputs/include/dmpvalve.in): both routes, and its errors."""
import os

import numpy as np
import pytest

from analysis.dumps import read_dump
from dmpvalve.paths import PEER_LMP
from conftest import ON_DEBIAN_LMP, ROOT, run_lmp

DECK = os.path.join(ROOT, "inputs", "validation", "poiseuille.in")


def test_python_route_registers_the_styles(plugin_built, tmp_path):
    """Debian's lmp (PYTHON, no PLUGIN): direct registration; LAMMPS 2025 (both): the
    loader answers 'plugin' and the deck runs plugin load."""
    res = run_lmp(DECK, dict(res=10, out=tmp_path))
    if ON_DEBIAN_LMP:
        assert "direct registration" in res.stdout
    else:
        assert "this LAMMPS has the PLUGIN package: plugin load" in res.stdout
        assert "Loading plugin: SPH: Lucy kernel" in res.stdout
    assert "POISEUILLE res=10" in res.stdout


def test_loading_twice_is_harmless(plugin_built, tmp_path):
    deck = tmp_path / "twice.in"
    deck.write_text(f"include {ROOT}/inputs/include/dmpvalve.in\n"
                    f"include {ROOT}/inputs/include/dmpvalve.in\n"
                    "units si\nregion b block 0 1 0 1 0 1\ncreate_box 1 b\n"
                    f"include {ROOT}/inputs/include/sph_state.in\n"
                    "pair_style dmp/sph\n")
    res = run_lmp(str(deck))
    assert "styles already loaded" in res.stdout


def test_missing_plugin_stops_with_the_file_and_the_fix(plugin_built, tmp_path):
    res = run_lmp(DECK, dict(res=10, out=tmp_path, dmp_plugin=tmp_path / "nope.so"), check=False)
    assert res.returncode != 0
    assert f"plugin library '{tmp_path / 'nope.so'}' not found" in res.stdout
    assert "make build" in res.stdout
    assert "Unrecognized pair style" not in res.stdout + res.stderr


def test_a_library_that_is_not_the_plugin_is_refused(plugin_built, tmp_path):
    fake = tmp_path / "libfake.so"
    fake.write_bytes(b"not an ELF file")
    res = run_lmp(DECK, dict(res=10, out=tmp_path, dmp_plugin=fake), check=False)
    assert res.returncode != 0
    assert "ERROR: dmpvalve loader: cannot open" in res.stdout


# the peer is LAMMPS 2021 with PLUGIN and without PYTHON: the plain plugin route, in the
# Debian pass (the 2025 pass tests that route in test_lammps_versions.py)
needs_peer = pytest.mark.skipif(not (os.path.isfile(PEER_LMP) and ON_DEBIAN_LMP),
                                reason="LAMMPS 2021 with PLUGIN not built (make peer), or "
                                       "not the Debian pass")


@needs_peer
def test_plugin_load_route_in_a_lammps_with_plugin(plugin_built, tmp_path):
    """The standard route: 'plugin load' through lammpsplugin_init(), in the LAMMPS that
    bench/build_peer.sh builds from the same source with the PLUGIN package."""
    res = run_lmp(DECK, dict(res=10, out=tmp_path, dmp_loader="plugin", check="no"),
                  lmp=PEER_LMP)
    assert "Loading plugin: SPH: Lucy kernel" in res.stdout
    assert "Loop time" in res.stdout
    # the same physics as through the python route in Debian's lmp
    (tmp_path / "debian").mkdir()
    run_lmp(DECK, dict(res=10, out=tmp_path / "debian"))
    plugin_route = read_dump(tmp_path / "poiseuille_res10_t0.5.dump")
    python_route = read_dump(tmp_path / "debian" / "poiseuille_res10_t0.5.dump")
    np.testing.assert_allclose(plugin_route["vx"], python_route["vx"], rtol=1e-9, atol=1e-15)


@needs_peer
def test_failed_plugin_load_stops_before_the_pair_style(plugin_built, tmp_path):
    res = run_lmp(DECK, dict(res=10, out=tmp_path, dmp_loader="plugin", check="no",
                             dmp_plugin=tmp_path / "nope.so"), lmp=PEER_LMP, check=False)
    assert res.returncode != 0
    assert "did not (make build" in res.stdout
    assert "Unrecognized pair style" not in res.stdout + res.stderr
