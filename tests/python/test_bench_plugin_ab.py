"""bench.plugin_ab, the interleaved A/B timing of plugin builds: two runs of one build give
both rows, positive timings, the same flow bit for bit (max |vy| / umax printed to 10
digits) and a ratio of 1 for the reference; a missing plugin stops with its path named."""
import pytest

from bench import plugin_ab
from conftest import LMP
from dmpvalve import lmp


def test_same_build_twice(plugin_built, tmp_path):
    out = tmp_path / "ab"
    results = plugin_ab.main([plugin_built, plugin_built, "--res", "20", "--nx", "20", "--steps", "100",
                              "--repeats", "2", "--lmp", LMP, "--out", str(out)])
    assert [label[0] for label in results] == ["A", "B"]
    runs = [t for ts in results.values() for t in ts]
    assert len(runs) == 4
    assert all(t["total"] > 0 and 0 < t["pair"] < t["total"] and t["modify"] > 0 for t in runs)
    # the same build, the same flow
    assert len({t["vyrel"] for t in runs}) == 1
    text = (out / "ab.md").read_text()
    assert text.count("dmpvalveplugin.so") == 2
    assert "| 1.000 | 1.000 |" in text


def test_missing_plugin_is_named(tmp_path, capsys):
    with pytest.raises(SystemExit):
        plugin_ab.parse_args([str(tmp_path / "nope.so")])
    assert "plugin '" + str(tmp_path / "nope.so") + "' does not exist" in capsys.readouterr().err


def test_valve_window_of_the_same_build_is_the_same_trajectory(plugin_built, tmp_path):
    """--scene valve: the first build writes the restart once, every window continues from
    it for --steps steps and dumps its last frame at %.17g; one build twice gives the same
    frame byte for byte ("yes"), and a frame that differs is flagged."""
    out = tmp_path / "ab"
    results = plugin_ab.main([plugin_built, plugin_built, "--scene", "valve", "--preset", "tiny",
                              "--start", "0.002", "--steps", "40", "--repeats", "1",
                              "--lmp", LMP, "--out", str(out)])
    runs = [t for ts in results.values() for t in ts]
    assert len(runs) == 2 and all(t["same"] for t in runs)
    logs = [lmp.read_log(str(out / f"{k}_r0" / "window.log"))[-1] for k in "AB"]
    assert [r["steps"] for r in logs] == [40, 40]
    assert "| yes |" in (out / "ab.md").read_text()
    results["B:x"] = [dict(runs[0], same=False)]
    assert "| **no** |" in plugin_ab.table(results)
