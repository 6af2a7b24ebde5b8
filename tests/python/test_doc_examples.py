"""The complete example deck of doc/pair_dmp_sph.md runs as written (a first deck copied from
the docs must not die of a missing neighbor command, a misplaced SPH state or a check)."""
import re

from conftest import ROOT, run_lmp


def _first_example(page):
    with open(f"{ROOT}/doc/{page}") as fh:
        text = fh.read()
    section = text.split("## Examples", 1)[1]
    return re.search(r"```\n(.*?)```", section, re.S).group(1)


def test_pair_dmp_sph_example_runs_as_written(plugin_built, tmp_path):
    deck = _first_example("pair_dmp_sph.md")
    assert deck.startswith("include ${dmp_root}/inputs/include/dmpvalve.in")
    assert "\nrun " in deck and "\nneighbor " in deck
    path = tmp_path / "example.in"
    path.write_text(deck)
    for nprocs in (1, 2):
        res = run_lmp(str(path), nprocs=nprocs, cwd=tmp_path, timeout=120)
        assert "Loop time" in res.stdout and "ERROR" not in res.stdout
        assert "WARNING" not in res.stdout, res.stdout[-2000:]
