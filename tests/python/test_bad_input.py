"""Every malformed command or file of doc/errors.md stops with its clear error (no crash, no
NaN, no run that goes on), and doc/errors.md lists every case."""
import os

import pytest

from bad_input_cases import CASES, run_case
from conftest import PLUGIN, ROOT


def test_there_are_at_least_20_cases_with_distinct_ids():
    ids = [c["id"] for c in CASES]
    assert len(ids) >= 20 and len(set(ids)) == len(ids)


@pytest.mark.parametrize("case", CASES, ids=[c["id"] for c in CASES])
def test_bad_input_gets_its_error(plugin_built, tiny_geometry, tmp_path, case):
    rc, out = run_case(case, str(tmp_path), tiny_geometry, plugin=PLUGIN)
    assert rc != 0, f"{case['id']} ran through:\n{out[-2000:]}"
    assert "ERROR" in out and case["expect"] in out, out[-3000:]
    assert "Segmentation" not in out and "Signal" not in out
    assert "Loop time" not in out, "the run went on before stopping"


def test_doc_table_lists_every_case():
    with open(os.path.join(ROOT, "doc", "errors.md")) as fh:
        doc = fh.read()
    for c in CASES:
        assert f"`{c['id']}`" in doc, c["id"]
        assert c["expect"].replace("|", "\\|") in doc, c["id"]
