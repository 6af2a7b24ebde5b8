"""Every malformed command or file of doc/errors.md stops with its clear error (no crash, no
NaN, no run that goes on), every input of its "valid" table runs through, and doc/errors.md
lists every case."""
import os

import pytest

import door_cases
from bad_input_cases import CASES, VALID, ran_through, run_case
from conftest import LMP, ON_DEBIAN_LMP, PLUGIN, ROOT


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


# ---- the doors (door_cases.py): the decks' -var, the tools, the sweep, the generator ----------
DOOR_BATCHES = door_cases.deck_batches(door_cases.DECKS)
BATCH_OF = {c["id"]: k for k, b in enumerate(DOOR_BATCHES) for c in b}


def test_door_cases_have_distinct_ids_and_messages():
    ids = [c["id"] for c in CASES + VALID + door_cases.CASES + door_cases.VALID]
    assert len(door_cases.CASES) >= 30 and len(set(ids)) == len(ids)
    expects = [c["expect"] for c in CASES + door_cases.CASES]
    assert len(set(expects)) == len(expects)
    assert all(c["expect"] is None and c["reason"] for c in door_cases.VALID)


@pytest.fixture(scope="module")
def door_deck_run(plugin_built, tiny_geometry, tmp_path_factory):
    """(rc, output) of batch k of the deck cases, each batch run once (one lmp start-up)."""
    runs = {}

    def run(k):
        if k not in runs:
            tmp = str(tmp_path_factory.mktemp(f"doors-deck-{k}"))
            runs[k] = door_cases.run_deck_batch(DOOR_BATCHES[k], tmp, tiny_geometry, lmp=LMP,
                                                plugin=PLUGIN)
        return runs[k]
    return run


@pytest.mark.parametrize("case", door_cases.DECKS, ids=[c["id"] for c in door_cases.DECKS])
def test_deck_door_gets_its_error(door_deck_run, case):
    rc, out = door_deck_run(BATCH_OF[case["id"]])
    said = [ln for ln in out.splitlines() if case["expect"] in ln]
    assert rc != 0 and said, out[-3000:]
    assert len(said) == 1 and said[0].startswith("ERROR: "), said
    assert "Loop time" not in out and "Traceback" not in out, out[-3000:]


def test_var_check_speaks_once_on_two_ranks(plugin_built, tiny_geometry, tmp_path):
    """Every rank runs the check; one message comes out, and every rank stops."""
    case = next(c for c in door_cases.DECKS if c["id"] == "var-typo")
    rc, out = door_cases.run_deck_batch([case], str(tmp_path), tiny_geometry, lmp=LMP,
                                        plugin=PLUGIN, nprocs=2)
    assert rc != 0 and out.count(case["expect"]) == 1, out[-3000:]
    assert "Loop time" not in out


def test_valid_deck_vars_run_and_the_record_says_what_was_used(plugin_built, tiny_geometry,
                                                               tmp_path):
    cases = [c for c in door_cases.VALID if c["kind"] == "deck"]
    # in batches as the error cases: those with a first run into their folder run alone
    for k, batch in enumerate(door_cases.deck_batches(cases)):
        rc, out = door_cases.run_deck_batch(batch, str(tmp_path / f"b{k}"), tiny_geometry,
                                            lmp=LMP, plugin=PLUGIN)
        assert ran_through(rc, out), ([c["id"] for c in batch], out[-3000:])
    first = door_cases.deck_batches(cases)[0]
    assert {"valid-dt-given", "valid-word-of-a-number"} <= {c["id"] for c in first}
    with open(tmp_path / "b0" / "valve_run.txt") as fh:
        rec = dict(line.split(" ", 1) for line in fh.read().splitlines())
    # dt given: no cfl rule; one spring step at tiny: no sub-cycling
    assert rec["dt_rule"] == "user" and rec["cfl"] == "none" and rec["subcycle"] == "none", rec
    assert rec["core"] == "no"


# the tool cases start no LAMMPS of their own (their run folder aside): once per suite, on
# the default hosts
tools_once = pytest.mark.skipif(not ON_DEBIAN_LMP, reason="no lmp involved: run with Debian's")


@pytest.fixture(scope="module")
def door_fixtures(plugin_built, tiny_geometry, tmp_path_factory):
    return door_cases.tool_fixtures(str(tmp_path_factory.mktemp("door-fixtures")),
                                    tiny_geometry, lmp=LMP, plugin=PLUGIN)


@tools_once
@pytest.mark.parametrize("case", door_cases.TOOLS, ids=[c["id"] for c in door_cases.TOOLS])
def test_tool_door_gets_its_error(door_fixtures, tmp_path, case):
    rc, out = door_cases.run_tool_case(case, str(tmp_path), door_fixtures)
    assert "Traceback" not in out, out[-3000:]
    said = [ln for ln in out.splitlines() if case["expect"] in ln]
    assert rc == 2 and len(said) == 1, (rc, out[-3000:])


@tools_once
@pytest.mark.parametrize("case", [c for c in door_cases.VALID if c["kind"] == "tool"],
                         ids=lambda c: c["id"])
def test_valid_tool_input_runs(door_fixtures, tmp_path, case):
    rc, out = door_cases.run_tool_case(case, str(tmp_path), door_fixtures)
    assert rc == 0, out[-3000:]


def test_doc_lists_every_door_case():
    with open(os.path.join(ROOT, "doc", "errors.md")) as fh:
        doc = fh.read()
    for c in door_cases.CASES:
        assert f"`{c['id']}`" in doc and c["expect"].replace("|", "\\|") in doc, c["id"]
    for c in door_cases.VALID:
        assert f"| `{c['id']}` | yes |" in doc, c["id"]
