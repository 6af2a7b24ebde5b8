"""The mistakes at the doors (issue 31): the decks' -var, the analysis tools, the sweep and
the generator, each with the error it must get; bad_input_cases.py writes them into
doc/errors.md ("The deck's and the tools' doors") and test_bad_input.py checks them.

A DECK case runs a deck (inputs/valve.in on the tiny scene, or a validation deck) with its
-var; the cases of one deck whose -var names differ share one lmp run (the -var check reports
every bad -var at once), and each checks its own message in that run's output. A TOOL case
runs `/usr/bin/python3 -m MODULE ARGS` on inputs made for it from one tiny valve run (a
copy of the run's folder with one file broken, a scene of another seed or spacing, a sweep
folder), and must stop with its one-line message, exit status 2 and no traceback. VALID
holds inputs that look like these mistakes and are not.
"""
import io
import json
import os
import runpy
import shutil
import sys
import traceback
import warnings
from contextlib import redirect_stderr, redirect_stdout

from dmpvalve import lmp as driver
from dmpvalve.paths import ROOT
from geometry import scene as scenes

VALVE = "inputs/valve.in"
# what every valve.in case runs with: the tiny scene, 1e-4 s, its folder
VALVE_VARS = {"preset": "tiny", "time": "0.0001"}
# the spacing of the tiny scenes made with another atom count (tiny's is 8e-4 m)
OTHER_DX = 7e-4


def deck_case(cid, what, expect, var, deck=VALVE, alone=False, pre=None):
    """var: the -var of the run ({OTHER_DX}: a tiny scene of another dx, made for it); pre:
    the -var of a first run into the same folder (its own lmp run: the case runs alone)."""
    return dict(kind="deck", id=cid, what=what, expect=expect, var=var, deck=deck,
                alone=alone or pre is not None, pre=pre, reason=None)


def tool_case(cid, what, expect, argv, prep=(), reason=None):
    """argv: MODULE and its arguments, with {RUN} (this case's copy of the tiny run),
    {GEOM} (the tiny scene), {OTHER_SEED}, {OTHER_DX} (tiny scenes of seed 2 and of another
    dx), {SWEEP} (a sweep folder made from the run) and {TMP} (the case's folder); prep:
    edits of the copies ('empty:FILE', 'text:FILE:TEXT', 'title_only', 'geom:PLACE',
    'undone', 'cut:FILE:BYTES', 'foreign:FOLDER')."""
    return dict(kind="tool", id=cid, what=what, expect=expect, argv=list(argv),
                prep=list(prep), reason=reason)


DECKS = [
    # --- -var names the deck does not read ------------------------------------------------
    deck_case("var-typo", "valve deck with -var tme (a typo of time)",
              "-var tme is not a variable of valve.in (the nearest it has: time)", {"tme": "1"}),
    deck_case("var-other-case", "valve deck with -var EPS (eps in capitals)",
              "-var EPS is not a variable of valve.in (the nearest it has: eps)",
              {"EPS": "1e-7"}),
    deck_case("var-other-deck", "valve deck with -var res, a variable of the channel decks",
              "-var res is not a variable of valve.in", {"res": "20"}),
    deck_case("var-scene-equal", "valve deck with -var yaxis, a value of the scene's file",
              "-var yaxis is not a variable a run sets: valve.in (or a file it reads) defines it "
              "as an equal-style variable", {"yaxis": "0.001"}),
    deck_case("var-deck-string", "valve deck with -var stiffest, a string the deck sets itself",
              "-var stiffest is not a variable a run sets: valve.in (or a file it reads) defines "
              "it as a string-style variable", {"stiffest": "sp"}),
    deck_case("var-retired", "valve deck with -var F_contract, the scene's force it no longer "
              "reads", "-var F_contract no longer sets anything: the force comes from -var "
              "F_calib", {"F_contract": "0.01"}),
    deck_case("word-F-calib", "valve deck with -var F_calib field",
              "F_calib = field must be auto or a number >= 0", {"F_calib": "field"}),
    deck_case("var-two-bad", "valve deck with two -var typos at once",
              "2 bad -var (the deck's header lists its variables and their values)",
              {"tme": "1", "restrt": "yes"}, alone=True),
    # --- yes/no and the other words -----------------------------------------------------------
    deck_case("yesno-restart-Yes", "valve deck with -var restart Yes",
              "restart = Yes must be yes or no", {"restart": "Yes"}),
    deck_case("yesno-continue-1", "valve deck with -var continue 1",
              "continue = 1 must be yes or no", {"continue": "1"}),
    deck_case("yesno-exclude-true", "valve deck with -var exclude true",
              "exclude = true must be yes or no", {"exclude": "true"}),
    deck_case("yesno-overwrite-Yes", "valve deck with -var overwrite Yes",
              "overwrite = Yes must be yes or no", {"overwrite": "Yes"}),
    deck_case("word-waveform", "valve deck with -var waveform Smooth",
              "waveform = Smooth must be square or smooth", {"waveform": "Smooth"}),
    deck_case("word-simd", "valve deck with -var simd avx", "simd = avx must be auto, baseline, "
              "avx2 or avx512", {"simd": "avx"}),
    deck_case("word-damping", "valve deck with -var damping dashpot",
              "damping = dashpot must be mixed, viscous or bond", {"damping": "dashpot"}),
    deck_case("word-damping-leaf", "valve deck with -var damping_leaf 1 (it stopped with "
              "'Invalid Boolean syntax')", "damping_leaf = 1 must be viscous or bond",
              {"damping_leaf": "1"}),
    deck_case("word-distribute", "valve deck with -var distribute all",
              "distribute = all must be peratom or total", {"distribute": "all"}),
    deck_case("word-fsi-noslip", "valve deck with -var fsi_noslip slip",
              "fsi_noslip = slip must be plain or mirror", {"fsi_noslip": "slip"}),
    deck_case("word-core", "valve deck with -var core yes",
              "core = yes must be no or a number in [0, 1)", {"core": "yes"}),
    # --- ranges ------------------------------------------------------------------------------
    deck_case("range-time-negative", "valve deck with -var time -1",
              "time = -1 must be a number > 0", {"time": "-1"}),
    deck_case("range-time-zero", "valve deck with -var time 0",
              "time = 0 must be a number > 0", {"time": "0"}),
    deck_case("range-total-word", "valve deck with -var total all",
              "total = all must be a number > 0", {"total": "all"}),
    deck_case("range-period-zero", "valve deck with -var period 0",
              "period = 0 must be a number > 0", {"period": "0"}),
    deck_case("range-nframes-zero", "valve deck with -var nframes 0",
              "nframes = 0 must be a whole number >= 1", {"nframes": "0"}),
    deck_case("range-nrows-fraction", "valve deck with -var nrows 2.5",
              "nrows = 2.5 must be a whole number >= 1", {"nrows": "2.5"}),
    deck_case("range-respa-zero", "valve deck with -var respa 0",
              "respa = 0 must be auto or a whole number >= 1", {"respa": "0"}),
    deck_case("range-dt-negative", "valve deck with -var dt -1e-5",
              "dt = -1e-5 must be a number > 0", {"dt": "-1e-5"}),
    deck_case("range-cfl-above", "valve deck with -var cfl 0.5, above fix dmp/sph's 0.25",
              "cfl = 0.5 must be auto or a number in (0, 0.25]", {"cfl": "0.5"}),
    deck_case("range-eps-negative", "valve deck with -var eps -1e-6",
              "eps = -1e-6 must be a number >= 0", {"eps": "-1e-6"}),
    deck_case("range-eps-wall-nan", "valve deck with -var eps_wall nan",
              "eps_wall = nan must be a number >= 0", {"eps_wall": "nan"}),
    deck_case("range-F-negative", "valve deck with -var F -0.01",
              "F = -0.01 must be a number >= 0", {"F": "-0.01"}),
    deck_case("range-seed-fraction", "valve deck with -var seed 1.5",
              "seed = 1.5 must be a whole number >= 0", {"seed": "1.5"}),
    deck_case("range-c0-word", "valve deck with -var c0 fast",
              "c0 = fast must be a number > 0", {"c0": "fast"}),
    deck_case("range-mu-negative", "valve deck with -var mu -1",
              "mu = -1 must be a number >= 0", {"mu": "-1"}),
    deck_case("range-skin-zero", "valve deck with -var skin 0",
              "skin = 0 must be a number > 0", {"skin": "0"}),
    # --- the validation decks ----------------------------------------------------------------
    # --- restarts ------------------------------------------------------------------------------
    deck_case("restart-other-scene", "valve deck continuing a restart with a scene of another "
              "dx (the mismatch was blamed on the scene's data file)",
              "the restart was written from another scene", {"continue": "yes",
                                                            "geom": "{OTHER_DX}"},
              pre={"restart": "yes"}),
    # --- outputs a run did not write -----------------------------------------------------------
    deck_case("out-holds-a-run", "valve deck, a fresh run into a -var out that holds another "
              "run's outputs (they were overwritten without a word)",
              "holds the outputs of another run (valve_run.txt, valve_thermo.txt, valve.dump); "
              "a fresh run would overwrite them: go on from its restart with -var continue yes, "
              "write to another -var out, or replace them with -var overwrite yes", {},
              pre={"restart": "yes"}),
    # --- the validation decks ----------------------------------------------------------------
    deck_case("couette-var-typo", "couette deck with -var ress (a typo of res)",
              "-var ress is not a variable of couette.in (the nearest it has: res)",
              {"ress": "10"}, deck="inputs/validation/couette.in"),
    deck_case("poiseuille-res-one", "poiseuille deck with -var res 1",
              "res = 1 must be a whole number >= 2", {"res": "1"},
              deck="inputs/validation/poiseuille.in"),
    deck_case("fsi-couette-var-style", "fsi_couette deck with -var style, which only the "
              "plain channel decks have", "-var style is not a variable of fsi_couette.in",
              {"style": "dmp"}, deck="inputs/validation/fsi_couette.in"),
    deck_case("hydrostatic-var-preset", "hydrostatic deck with -var preset, a valve deck's",
              "-var preset is not a variable of hydrostatic.in", {"preset": "tiny"},
              deck="inputs/validation/hydrostatic.in"),
    deck_case("fsi-box-newton", "fsi_box deck with -var newton of",
              "newton = of must be on or off", {"newton": "of"},
              deck="inputs/validation/fsi_box.in"),
    deck_case("periodic-box-obstacle", "periodic_box deck with -var obstacle true",
              "obstacle = true must be yes or no", {"obstacle": "true"},
              deck="inputs/validation/periodic_box.in"),
    deck_case("cantilever-gamma", "lsm_cantilever deck with -var gamma crit",
              "gamma = crit must be critical or a number >= 0", {"gamma": "crit"},
              deck="inputs/validation/lsm_cantilever.in"),
]

TOOLS = [
    # --- a dump against its scene, empty and broken files --------------------------------------
    tool_case("agglomerates-empty-dump", "analysis.agglomerates on an empty dump",
              "valve.dump is empty (a LAMMPS text dump): the run stopped before writing it",
              ["analysis.agglomerates", "{RUN}/valve.dump", "--quiet"], ["empty:valve.dump"]),
    tool_case("agglomerates-no-dump", "analysis.agglomerates on a dump that is not there",
              "nosuch.dump: no such file (a LAMMPS text dump)",
              ["analysis.agglomerates", "{RUN}/nosuch.dump", "--quiet"]),
    tool_case("agglomerates-other-seed", "analysis.agglomerates, a dump against the scene of "
              "another seed (the same atom count)", "atoms have another type than in",
              ["analysis.agglomerates", "{RUN}/valve.dump", "--scene", "{OTHER_SEED}",
               "--quiet"]),
    tool_case("agglomerates-other-dx", "analysis.agglomerates, a dump against a scene of "
              "another dx", "the dump was not written from this scene (give the run's own "
              "scene)", ["analysis.agglomerates", "{RUN}/valve.dump", "--scene", "{OTHER_DX}",
                         "--quiet"]),
    tool_case("agglomerates-scene-is-run", "analysis.agglomerates with --scene a run folder",
              "is a valve run folder (its valve_run.txt: inputs/valve.in's -var out), not a "
              "scene folder", ["analysis.agglomerates", "{RUN}/valve.dump", "--scene", "{RUN}",
                               "--quiet"]),
    tool_case("leaflets-scene-folder", "analysis.leaflet_accumulation on a scene folder",
              "is a scene folder (its valve.json: geometry.valve's --out), not a valve run "
              "folder", ["analysis.leaflet_accumulation", "{GEOM}"]),
    tool_case("leaflets-garbage-dump", "analysis.leaflet_accumulation on a dump that is text "
              "of another kind", "unexpected line in a dump header: 'hello'",
              ["analysis.leaflet_accumulation", "{RUN}"], ["text:valve.dump:hello\n"]),
    tool_case("fluid-pairs-empty-dump", "analysis.fluid_pairs on a run whose dump has no "
              "frame (it used to answer nothing, exit 0)", "holds no frame (no 'ITEM: ATOMS')",
              ["analysis.fluid_pairs", "{RUN}"], ["text:valve.dump:\n\n"]),
    tool_case("fluid-pairs-scene-gone", "analysis.fluid_pairs on a run whose record names a "
              "scene folder that is gone", "which holds no scene",
              ["analysis.fluid_pairs", "{RUN}"], ["geom:{TMP}/gone"]),
    tool_case("plots-dump-cut-short", "analysis.valve_plots on a run whose dump was cut in a "
              "frame (a run killed while writing it)",
              "dump ends inside a frame's atom lines, after",
              ["analysis.valve_plots", "{RUN}"], ["cut:valve.dump:300000"]),
    tool_case("plots-thermo-title-only", "analysis.valve_plots on a series with its title "
              "line only", "has no rows (its title line only)",
              ["analysis.valve_plots", "{RUN}"], ["title_only"]),
    tool_case("plots-thermo-words", "analysis.valve_plots on a series with a row of words",
              "not a table of numbers", ["analysis.valve_plots", "{RUN}"],
              ["text:valve_thermo.txt:# time Q\n0.0 nan-ish\n"]),
    tool_case("plots-sweep-folder", "analysis.valve_plots on a sweep folder",
              "is a sweep folder (its sweep.json: analysis.sweep's --out), not a valve run "
              "folder", ["analysis.valve_plots", "{SWEEP}"]),
    tool_case("plots-negative-period", "analysis.valve_plots --period -3",
              "argument --period: must be > 0, got -3",
              ["analysis.valve_plots", "{RUN}", "--period", "-3"]),
    tool_case("animation-no-folder", "analysis.valve_animation on a folder that is not there",
              "no such folder; give a valve run folder",
              ["analysis.valve_animation", "{TMP}/nosuch", "--quiet"]),
    tool_case("animation-file", "analysis.valve_animation on the dump instead of its folder",
              "is a file, not a folder; give a valve run folder",
              ["analysis.valve_animation", "{RUN}/valve.dump", "--quiet"]),
    tool_case("report-run-folder", "analysis.sweep_report on a run folder",
              "not a sweep folder (with a sweep.json: analysis.sweep's --out)",
              ["analysis.sweep_report", "{RUN}", "--quiet"]),
    tool_case("report-time-outside", "analysis.sweep_report --t-report beyond the runs' last "
              "frame (it reported the last frame's sizes under that time)",
              "--t-report 5 s lies outside", ["analysis.sweep_report", "{SWEEP}", "--t-report",
                                              "5", "--quiet"]),
    tool_case("report-nothing-finished", "analysis.sweep_report on a sweep with no finished "
              "run", "no finished run in", ["analysis.sweep_report", "{SWEEP}", "--quiet"],
              ["undone"]),
    tool_case("report-compare-form", "analysis.sweep_report --compare without LABEL=",
              "give LABEL=DIR (a sweep folder)",
              ["analysis.sweep_report", "{SWEEP}", "--compare", "{SWEEP}", "--quiet"]),
    tool_case("keep-not-a-sweep", "analysis.sweep_keep on a run folder",
              "has no sweep.json: not a sweep folder",
              ["analysis.sweep_keep", "{RUN}", "{TMP}/kept", "--quiet"]),
    tool_case("keep-into-itself", "analysis.sweep_keep with the sweep folder as the kept one",
              "is the sweep folder itself: give another",
              ["analysis.sweep_keep", "{SWEEP}", "{SWEEP}", "--quiet"]),
    tool_case("validate-no-dump", "analysis.validate on a folder without the deck's dumps",
              "poiseuille_res10_t0.05.dump: No such file or directory",
              ["analysis.validate", "poiseuille", "{TMP}", "--res", "10"]),
    tool_case("channel-plot-no-dump", "analysis.plot_channel on a folder without the deck's "
              "dumps", "couette_res10_t0.05.dump: No such file or directory",
              ["analysis.plot_channel", "couette", "{TMP}", "--res", "10"]),
    # --- sweep folders ----------------------------------------------------------------------
    tool_case("sweep-eps-same-folder", "analysis.sweep with two eps that share a folder name",
              "would share the run folder", ["analysis.sweep", "--out", "{TMP}/sw", "--eps",
                                             "1.234e-7", "1.2345e-7", "--dry-run"]),
    tool_case("sweep-out-run-folder", "analysis.sweep --out a valve run folder",
              "is a valve run folder (its valve_run.txt), not a sweep folder",
              ["analysis.sweep", "--out", "{RUN}", "--eps", "1e-7", "--dry-run"]),
    tool_case("sweep-keep-other-sweep", "analysis.sweep --keep a kept folder of a sweep of "
              "another duration (its index listed only the new sweep's runs)",
              "is of another sweep (time", ["analysis.sweep", "--out", "{TMP}/sw", "--geom",
                                            "{GEOM}", "--eps", "3e-7", "--time", "7",
                                            "--keep", "{SWEEP}", "--dry-run"]),
    tool_case("sweep-keep-other-step", "analysis.sweep --keep a kept run of another fluid "
              "step (density ab2, cfl 0.125: tiny's default) with -var density predict "
              "(cfl auto: 0.0625)", "holds a run at density ab2, cfl 0.125; this sweep runs "
              "density predict, cfl 0.0625", ["analysis.sweep", "--out", "{TMP}/sw", "--geom",
                                              "{GEOM}", "--preset", "tiny", "--eps", "1e-7",
                                              "--time", "0.001", "--var", "density=predict",
                                              "--keep", "{SWEEP}", "--dry-run"]),
    tool_case("sweep-foreign-outputs", "analysis.sweep over a run folder whose outputs it did "
              "not write", "holds the outputs of a run this sweep did not start",
              ["analysis.sweep", "--out", "{TMP}/sw", "--eps", "1e-7", "--dry-run"],
              ["foreign:sw/eps_1e-07"]),
    # --- scenes that cannot work -------------------------------------------------------------
    tool_case("scene-no-leaflet-springs", "geometry.valve with leaflets without springs "
              "(it stopped with a ZeroDivisionError)", "the leaflets need springs (K > 0)",
              ["geometry.valve", "--preset", "tiny", "--out", "{TMP}/g", "--quiet", "--set",
               "Kb_leaf=0"]),
    tool_case("scene-no-repulsion", "geometry.valve without the fluid-solid repulsion",
              "without the fluid-solid repulsion (K > 0) the fluid passes through the walls",
              ["geometry.valve", "--preset", "tiny", "--out", "{TMP}/g", "--quiet", "--set",
               "Krep_ref=0"]),
    tool_case("scene-h-below-spacing", "geometry.valve with h = 0.5 dx",
              "h_over_dx = 0.5: the SPH kernel support h must be 1.2 to 10 particle spacings",
              ["geometry.valve", "--preset", "tiny", "--out", "{TMP}/g", "--quiet", "--set",
               "h_over_dx=0.5"]),
    tool_case("scene-band-wider-than-lumen", "geometry.valve with a near-leaflet band of 0.5 m",
              "the near-leaflet band is as wide as the lumen",
              ["geometry.valve", "--preset", "tiny", "--out", "{TMP}/g", "--quiet",
               "--near-band", "0.5"]),
]

CASES = DECKS + TOOLS

VALID = [
    deck_case("valid-var-of-include", "valve deck with -var dmp_loader python, a variable of "
              "inputs/include/dmpvalve.in", None, {"dmp_loader": "python"}),
    deck_case("valid-whole-number-with-point", "valve deck with -var nframes 30.0", None,
              {"nframes": "30.0"}),
    deck_case("valid-word-of-a-number", "valve deck with -var core no", None, {"core": "no"}),
    deck_case("valid-dt-given", "valve deck with -var dt given (no cfl used)", None,
              {"dt": "1e-5"}),
    deck_case("valid-scene-variable", "valve deck with -var Kb_leaf, a variable of the scene's "
              "valve.params.in", None, {"Kb_leaf": "9165.52796186"}),
    tool_case("valid-no-sticky", "geometry.valve --sticky-fraction 0", None,
              ["geometry.valve", "--preset", "tiny", "--out", "{TMP}/g", "--quiet",
               "--no-png", "--sticky-fraction", "0"]),
    tool_case("valid-close-eps", "analysis.sweep --eps 1.23e-7 1.24e-7 (they differ in the "
              "third digit)", None, ["analysis.sweep", "--out", "{TMP}/sw", "--geom", "{GEOM}", "--eps",
                     "1.23e-7", "1.24e-7", "--dry-run", "--quiet"]),
]
VALID[0]["reason"] = ("the deck reads the variables of the files it includes too (this one "
                      "says which loader takes the plugin)")
VALID[1]["reason"] = "30.0 is the whole number 30; LAMMPS reads it as such"
VALID[2]["reason"] = "core takes a fraction of h or the word no (no core repulsion)"
VALID[3]["reason"] = ("a dt given overrides the cfl rule; the run record then says 'cfl none' "
                      "(and 'subcycle none' with one spring step): what the run used")
VALID[4]["reason"] = ("the scene's index variables (valve.params.in) are the deck's too: a "
                      "-var sets them for this run")
VALID[5]["reason"] = "a scene without sticky particles, the control of the eps sweep"
VALID[6]["reason"] = "eps_1.23e-07 and eps_1.24e-07 are two folders"
# a fresh run into a folder that holds outputs: the ways that are not a mistake (each its own
# lmp run: a first run into the same folder, or one in a folder of its own)
VALID += [
    deck_case("valid-continue-over-a-run", "valve deck with -var continue yes into a folder "
              "that holds a run's outputs and its restart", None,
              {"continue": "yes", "time": "0.0002"}, pre={"restart": "yes"}),
    deck_case("valid-overwrite-a-run", "valve deck with -var overwrite yes into a folder that "
              "holds a run's outputs", None, {"overwrite": "yes"}, pre={}),
    deck_case("valid-empty-out", "valve deck, a fresh run into an existing empty folder", None,
              {}, alone=True),
]
VALID[-3]["reason"] = ("a continued run appends to the outputs of the run that wrote the "
                       "restart: they are its own")
VALID[-2]["reason"] = ("the user says the outputs there may go (make run, analysis.sweep, "
                       "analysis.valve_job's first piece and the benchmarks say so of their "
                       "own folders)")
VALID[-1]["reason"] = "nothing there to overwrite (the deck needs the folder to exist)"


# ------------------------------------------------------------------------------------------
# deck cases
# ------------------------------------------------------------------------------------------

def deck_batches(cases):
    """The cases grouped into lmp runs: one deck, no -var name twice, 'alone' by itself."""
    batches = []
    for c in cases:
        fit = None if c["alone"] else next(
            (b for b in batches if b[0]["deck"] == c["deck"] and not b[0]["alone"]
             and not set(c["var"]) & {k for x in b for k in x["var"]}), None)
        if fit is None:
            batches.append([c])
        else:
            fit.append(c)
    return batches


def run_deck_batch(batch, tmp, tiny_geom, lmp=None, plugin=None, nprocs=1):
    """Runs the batch's deck with all its -var in folder tmp, emptied first (the folder is
    the batch's: a case finds there only what its own first run wrote); returns (rc,
    output)."""
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    deck = batch[0]["deck"]
    variables = {"out": tmp}
    if deck == VALVE:
        variables.update(VALVE_VARS, geom=tiny_geom)
    how = dict(cwd=tmp, check=False, timeout=300, lmp=lmp, plugin=plugin, nprocs=nprocs)
    for c in batch:
        if c["pre"] is not None:
            res = driver.run(os.path.join(ROOT, deck), dict(variables, **c["pre"]), **how)
            if res.returncode != 0:
                return res.returncode, "the first run failed:\n" + res.stdout + res.stderr
        slots = {}
        if any("{OTHER_DX}" in v for v in c["var"].values()):
            slots["OTHER_DX"] = os.path.join(tmp, "scene-dx")
            scenes.generate(slots["OTHER_DX"], "tiny", dx=OTHER_DX, png=False)
        variables.update({k: v.format(**slots) for k, v in c["var"].items()})
    res = driver.run(os.path.join(ROOT, deck), variables, **how)
    return res.returncode, res.stdout + res.stderr


# ------------------------------------------------------------------------------------------
# tool cases
# ------------------------------------------------------------------------------------------

def tool_fixtures(root, tiny_geom, lmp=None, plugin=None):
    """What the tool cases read, made once in root: a tiny valve run (4 frames of 1 ms),
    scenes of another seed and of another dx, and a sweep folder holding the run."""
    fx = {"GEOM": str(tiny_geom), "RUN0": os.path.join(root, "run"),
          "OTHER_SEED": os.path.join(root, "scene-s2"), "OTHER_DX": os.path.join(root, "scene-dx"),
          "SWEEP0": os.path.join(root, "sweep")}
    if not os.path.isfile(os.path.join(fx["RUN0"], "valve.dump")):
        os.makedirs(fx["RUN0"], exist_ok=True)
        driver.run(os.path.join(ROOT, VALVE), dict(VALVE_VARS, geom=tiny_geom, time="0.001",
                                                   nframes=4, nrows=10, out=fx["RUN0"],
                                                   overwrite="yes"),    # the fixture's own
                   cwd=fx["RUN0"], timeout=300, lmp=lmp, plugin=plugin)
    if not os.path.isfile(os.path.join(fx["OTHER_SEED"], "valve.json")):
        scenes.generate(fx["OTHER_SEED"], "tiny", seed=2, png=False)
    if not os.path.isfile(os.path.join(fx["OTHER_DX"], "valve.json")):
        scenes.generate(fx["OTHER_DX"], "tiny", dx=OTHER_DX, png=False)
    run = os.path.join(fx["SWEEP0"], "eps_1e-07")
    if not os.path.isfile(os.path.join(run, "done.json")):
        shutil.copytree(fx["RUN0"], run, dirs_exist_ok=True)
        # the agglomerate series analysis.sweep writes after each run (its first two frames)
        with open(os.path.join(run, "valve_agglomerates.csv"), "w") as fh:
            fh.write("time,mean_size,mean_near,mean_far\n0,1,1,1\n0.001,1,1,1\n")
        with open(os.path.join(run, "done.json"), "w") as fh:
            json.dump({"wall_s": 1.0, "summary": {}}, fh)
        with open(os.path.join(fx["SWEEP0"], "sweep.json"), "w") as fh:
            json.dump({"runs": [{"eps": 1e-7, "folder": "eps_1e-07"}], "time": 0.001,
                       "geom": str(tiny_geom)}, fh)
    return fx


def _prep(c, tmp, fx):
    """The case's copies (its run, its sweep) with its edits; returns the placeholders."""
    slots = dict(fx, TMP=tmp, RUN=os.path.join(tmp, "run"), SWEEP=os.path.join(tmp, "sweep"))
    shutil.copytree(fx["RUN0"], slots["RUN"], dirs_exist_ok=True)
    shutil.copytree(fx["SWEEP0"], slots["SWEEP"], dirs_exist_ok=True)
    for edit in c["prep"]:
        what, _, arg = edit.partition(":")
        if what == "empty":
            open(os.path.join(slots["RUN"], arg), "w").close()
        elif what == "text":
            name, _, text = arg.partition(":")
            with open(os.path.join(slots["RUN"], name), "w") as fh:
                fh.write(text)
        elif what == "cut":   # the file's first BYTES, as a run killed while writing it
            name, _, size = arg.partition(":")
            path = os.path.join(slots["RUN"], name)
            with open(path, "rb") as fh:
                head = fh.read(int(size))
            with open(path, "wb") as fh:
                fh.write(head)
        elif what == "title_only":
            path = os.path.join(slots["RUN"], "valve_thermo.txt")
            with open(path) as fh:
                title = fh.readline()
            with open(path, "w") as fh:
                fh.write(title)
        elif what == "geom":
            path = os.path.join(slots["RUN"], "valve_run.txt")
            with open(path) as fh:
                lines = [ln for ln in fh if not ln.startswith("geom ")]
            with open(path, "w") as fh:
                fh.writelines(lines + [f"geom {arg.format(**slots)}\n"])
        elif what == "undone":
            os.remove(os.path.join(slots["SWEEP"], "eps_1e-07", "done.json"))
        elif what == "foreign":
            os.makedirs(os.path.join(tmp, arg), exist_ok=True)
            shutil.copy(os.path.join(slots["RUN"], "valve_run.txt"), os.path.join(tmp, arg))
        else:
            raise ValueError(f"unknown prep {edit!r}")
    return slots


def run_tool_case(c, tmp, fx):
    """Runs the case's command in folder tmp as `python3 -m MODULE ARGS` would, in this
    process (runpy: the module's own __main__ block, without a new interpreter's start-up);
    returns (exit status, stdout + stderr, with the traceback of an exception)."""
    os.makedirs(tmp, exist_ok=True)
    slots = _prep(c, tmp, fx)
    argv = [a.format(**slots) for a in c["argv"]]
    out, saved, rc = io.StringIO(), sys.argv, 0
    sys.argv = argv
    try:
        with warnings.catch_warnings(), redirect_stdout(out), redirect_stderr(out):
            warnings.simplefilter("ignore", RuntimeWarning)  # runpy: the module imported already
            runpy.run_module(argv[0], run_name="__main__", alter_sys=True)
    except SystemExit as e:
        rc = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        if isinstance(e.code, str):
            out.write(e.code + "\n")
    except Exception:  # a bug, or a user's mistake still without its message
        rc = 1
        out.write(traceback.format_exc())
    finally:
        sys.argv = saved
    return rc, out.getvalue()


def tool_message(output):
    """The tool's one-line error: its ERROR line, else the last line (argparse's, the
    generator's and the sweep's 'prog: error' lines)."""
    lines = [ln.strip() for ln in output.splitlines() if ln.strip()]
    return next((ln for ln in lines if ln.startswith("ERROR")), lines[-1] if lines else "")
