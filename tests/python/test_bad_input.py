"""Every malformed command or file of doc/errors.md stops with its clear error (no crash, no
NaN, no run that goes on), every input of its "valid" table runs through, and doc/errors.md
lists every case."""
import os

import pytest

from bad_input_cases import CASES, VALID, ran_through, run_case
from conftest import LMP, PLUGIN, ROOT


def test_cases_have_distinct_ids_and_messages():
    ids = [c["id"] for c in CASES + VALID]
    assert len(CASES) >= 67 and len(set(ids)) == len(ids)
    # each case checks its own message, not one another case's words would also satisfy
    expects = [c["expect"] for c in CASES]
    for k, e in enumerate(expects):
        others = [c["id"] for j, c in enumerate(CASES) if j != k and e == c["expect"]]
        assert not others, (CASES[k]["id"], others)
    assert all(c["expect"] is None and c["reason"] for c in VALID)


@pytest.mark.parametrize("case", CASES, ids=[c["id"] for c in CASES])
def test_bad_input_gets_its_error(plugin_built, tiny_geometry, tmp_path, case):
    rc, out = run_case(case, str(tmp_path), tiny_geometry, lmp=LMP, plugin=PLUGIN)
    assert rc != 0, f"{case['id']} ran through:\n{out[-2000:]}"
    assert "ERROR" in out and case["expect"] in out, out[-3000:]
    assert "the first deck failed" not in out, out[-3000:]
    assert "Segmentation" not in out and "Signal" not in out
    assert "Loop time" not in out, "the run went on before stopping"


# checks that reduce over the atoms of every rank: on 2 ranks each must stop all ranks with
# its message (the atoms it names may sit on either), none may hang
TWO_RANKS = ["fix-rho-far-from-rho0", "fix-also-nve", "fix-sph-on-solids", "contract-overlap",
             "exclude-fluid-group", "pair-none-fluid", "fsi-fluid-fluid",
             "restart-state-other-id"]


@pytest.mark.parametrize("cid", TWO_RANKS)
def test_collective_checks_stop_two_ranks(plugin_built, tmp_path, cid):
    case = next(c for c in CASES if c["id"] == cid)
    rc, out = run_case(case, str(tmp_path), lmp=LMP, plugin=PLUGIN, nprocs=2)
    assert rc != 0 and case["expect"] in out, out[-3000:]
    assert "Loop time" not in out


@pytest.mark.parametrize("case", VALID, ids=[c["id"] for c in VALID])
def test_valid_input_runs(plugin_built, tmp_path, case):
    rc, out = run_case(case, str(tmp_path), lmp=LMP, plugin=PLUGIN)
    assert ran_through(rc, out), out[-3000:]


def test_doc_table_lists_every_case():
    with open(os.path.join(ROOT, "doc", "errors.md")) as fh:
        doc = fh.read()
    for c in CASES:
        assert f"`{c['id']}`" in doc, c["id"]
        assert c["expect"].replace("|", "\\|") in doc, c["id"]
    for c in VALID:
        assert f"| `{c['id']}` | yes |" in doc, c["id"]
