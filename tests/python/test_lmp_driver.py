"""dmpvalve.lmp, the one way the Python starts LAMMPS: its command lines, its environment and
its reading of LAMMPS's output (on made-up text; the decks' own runs are the other tests)."""
import pytest

from dmpvalve.paths import ROOT, VALVE_DECK
from dmpvalve import lmp

LOG = """\
Step Time v_Q
       0            0            0
     100        0.001    2.5e-05
Loop time of 1.25 on 2 procs for 100 steps with 3556 atoms

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.5        | 0.6        | 0.7        |   1.0 | 48.00
Bond    | 0.1        | 0.15       | 0.2        |   2.0 | 12.00
Other   |            | 0.05       |            |       |  4.00

Neighbor list builds = 7
VALVE preset=tiny time=0.001 steps=100 atoms=3556 gap1=1.0000e-03
"""


def test_command_line_plugin_and_launcher(monkeypatch):
    monkeypatch.delenv("DMPVALVE_PLUGIN", raising=False)
    monkeypatch.delenv("DMPVALVE_MPIRUN", raising=False)
    monkeypatch.setenv("DMPVALVE_LMP", "/opt/lmp")
    cmd = lmp.command("d.in", {"res": 20, "out": "out/x"})
    assert cmd == ["/opt/lmp", "-in", "d.in", "-log", "none", "-var", "dmp_root", ROOT,
                   "-var", "res", "20", "-var", "out", "out/x"]
    # the environment's plugin, unless the caller names one; mpirun for more than one rank
    monkeypatch.setenv("DMPVALVE_PLUGIN", "/p.so")
    assert cmd[:-6] + ["-var", "dmp_plugin", "/p.so"] == lmp.command("d.in", {})
    mine = lmp.command("d.in", {"dmp_plugin": "/mine.so"}, nprocs=2, lmp="lmp", screen="none",
                       prefix=["perf", "--"])
    assert mine[:5] == ["mpirun", "--oversubscribe", "-np", "2", "perf"]
    assert mine.count("dmp_plugin") == 1 and "/mine.so" in mine and "-screen" in mine
    one = lmp.command("d.in", nprocs=1, mpirun="srun", always_mpirun=True)
    assert one[:3] == ["srun", "-np", "1"]


def test_environment_of_a_run(monkeypatch):
    monkeypatch.setenv("OMP_NUM_THREADS", "8")
    monkeypatch.setenv("OMPI_ALLOW_RUN_AS_ROOT", "0")
    env = lmp.mpi_env({"EXTRA": "1"})
    assert env["OMP_NUM_THREADS"] == "1" and env["EXTRA"] == "1"
    assert env["OMPI_ALLOW_RUN_AS_ROOT"] == "0"          # the caller's setting stands


def test_log_and_summary_parsing():
    run, = lmp.parse_log(LOG)
    assert (run["loop"], run["procs"], run["steps"], run["atoms"]) == (1.25, 2, 100, 3556)
    assert run["v_Q"] == 2.5e-05 and "Step" not in run
    assert (run["min_pair"], run["t_pair"], run["max_pair"], run["pct_pair"]) == \
        (0.5, 0.6, 0.7, 48.0)
    assert run["t_bond"] == 0.15 and run["neigh_builds"] == 7
    assert (run["t_other"], run["pct_other"]) == (0.05, 4.0) and "min_other" not in run
    s = lmp.summary(LOG, "VALVE")
    assert s == {"preset": "tiny", "time": 0.001, "steps": 100.0, "atoms": 3556.0,
                 "gap1": 1e-3}
    assert lmp.summary(LOG, "POISEUILLE") is None


def test_deck_defaults_are_the_decks_index_variables():
    d = lmp.deck_defaults(VALVE_DECK)
    assert {"preset", "respa", "cfl", "skin", "geom"} <= set(d)
    assert d["geom"] == "${dmp_root}/build/valve/${preset}-s${seed}"


def test_a_failed_run_says_what_failed(tmp_path):
    deck = tmp_path / "bad.in"
    deck.write_text("nonsense_command\n")
    with pytest.raises(lmp.LmpError, match="failed"):
        lmp.run(deck, cwd=tmp_path)
    res = lmp.run(deck, cwd=tmp_path, check=False)
    assert res.returncode != 0 and lmp.error_lines(res.stdout + res.stderr)
