"""Kills at moments the test does not choose: the cluster job (analysis.valve_job) and the
eps sweep (analysis.sweep), each SIGKILLed as a batch system ends a job (the whole session:
driver, mpirun, every rank) at moments drawn with a fixed seed, started again each time,
give at the end every file of a run that was never interrupted, byte for byte.

The moments are delays after each start, drawn uniformly over a window of about half the
uninterrupted run's wall time, so that they fall in every phase of a piece (the driver's
start, the cut of a killed piece, LAMMPS's start, mid-piece, the restart copy and the state
update after it) and, as the job goes on from kill to kill, in every piece."""
import json
import os
import random
import re
import shutil
import subprocess
import sys
import time

import pytest

from conftest import ON_DEBIAN_LMP, ROOT, mpi_env
from test_cluster_job import MPI2, job_cmd, kill_session, run_job

SEED = 32
# tiny preset, 3 pieces of 40 steps; 12 frames and 24 rows, the floats of the dumps to 17
# digits so that a resumed piece that differs in any bit shows
TIME, PIECE = 0.0015, 0.0005
VARS = ["preset=tiny", "nframes=12", "nrows=24", "dumpfmt=%.17g"]
KILLS = {1: 20, 2: 10}           # at least 30 kills in all
KILLS_PER_TRIAL = 10             # then the job is resumed to its end and compared
# the drawn kills test the drivers' files, which do not depend on the LAMMPS that runs the
# pieces: they run in make test's pass with Debian's lmp only (about a minute); the kills at
# each phase and the damage tests run in both
DRAWN = pytest.mark.skipif(not ON_DEBIAN_LMP, reason="drawn kills: in the Debian pass only")


# --- comparing two runs' folders ------------------------------------------------------
# the parts of a LAMMPS log that are measurements of the machine, not of the run
TIMING = re.compile(r"^(Loop time of |Total wall time|Performance:)|CPU use with|\||CPU = ")


def normal_log(path, out):
    """A log with the run's folder named OUT and its timings left out (the lines above and
    the thermo's last column, CPULeft), the rest as written."""
    with open(path, errors="replace") as fh:
        lines = fh.read().replace(str(out), "OUT").splitlines()
    kept, thermo = [], False
    for ln in lines:
        if ln.split()[:1] == ["Step"]:      # LAMMPS 2025 indents the header
            thermo = True
        elif ln.startswith("Loop time of"):
            thermo = False
        if TIMING.search(ln):
            continue
        kept.append(ln.rsplit(None, 1)[0] if thermo and ln.strip() else ln)
    return kept


def job_files(out):
    """What a job leaves that is the run's (not the driver's bookkeeping): the deck's
    outputs in OUT and the pieces' logs in OUT/job."""
    top = sorted(f for f in os.listdir(out) if os.path.isfile(os.path.join(out, f)))
    logs = sorted(os.path.join("job", f) for f in os.listdir(os.path.join(out, "job"))
                  if f.startswith("log."))
    return top + logs


def differences(ref, out, names=None):
    """The files of ref that out lacks or holds otherwise (logs compared by normal_log),
    and the files out has that ref has not."""
    names = names or job_files(ref)
    mine = set(job_files(out)) if os.path.isdir(os.path.join(out, "job")) else set()
    bad = [f"{f} (extra)" for f in sorted(mine - set(names))]
    for name in names:
        a, b = os.path.join(ref, name), os.path.join(out, name)
        if not os.path.isfile(b):
            bad.append(f"{name} (missing)")
        elif name.startswith("job/log.") or os.path.basename(name) == "log.lammps":
            if normal_log(a, ref) != normal_log(b, out):
                bad.append(f"{name} (log differs)")
        else:
            with open(a, "rb") as fa, open(b, "rb") as fb:
                if fa.read() != fb.read():
                    bad.append(f"{name} ({os.path.getsize(b)} bytes, not "
                               f"{os.path.getsize(a)})")
    return bad


# --- killing at drawn moments ---------------------------------------------------------
def run_until_killed(cmd, delay):
    """Starts cmd in a session of its own and kills the session after delay seconds;
    returns None when it was killed, else its exit code (it ended first)."""
    proc = subprocess.Popen(cmd, cwd=ROOT, env=mpi_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        return proc.wait(timeout=delay)
    except subprocess.TimeoutExpired:
        kill_session(proc.pid)
        proc.wait()
        return None
    finally:
        kill_session(proc.pid)


def kill_trials(make_cmd, resume, compare, kills, window, rng, tmp_path, tag):
    """Trials until `kills` kills: in each, a fresh folder is started and killed after a
    drawn delay, again and again (KILLS_PER_TRIAL times, or until the run ends before its
    kill), then resumed to its end and compared. Returns (kills, trials, files compared,
    the failures: one line per trial whose files differ)."""
    done, trials, compared, failures = 0, 0, 0, []
    while done < kills:
        trials += 1
        out = tmp_path / f"{tag}-trial{trials}"
        moments = []
        while len(moments) < KILLS_PER_TRIAL and done < kills:
            delay = rng.uniform(0.0, window)
            rc = run_until_killed(make_cmd(out), delay)
            if rc is not None:          # it ended before its kill
                break
            moments.append(round(delay, 2))
            done += 1
        res = resume(out)
        n, bad = compare(out)
        compared += n
        if res.returncode != 0 or bad:
            failures.append(f"trial {trials} (kills after {moments} s): exit "
                            f"{res.returncode} {res.stderr.strip()[-300:]!r}; {bad}")
    return done, trials, compared, failures


def report(what, kills, trials, compared, failures, t0):
    line = (f"{what}: {kills} kills in {trials} trials, {compared} files compared, "
            f"{len(failures)} trials failed, {time.time() - t0:.0f} s")
    print(line)
    assert not failures, line + "\n" + "\n".join(failures)


# --- the cluster job ------------------------------------------------------------------
HOW = dict(time=TIME, piece=PIECE, variables=VARS)


@pytest.fixture(scope="module")
def references(plugin_built, tiny_geometry, tmp_path_factory):
    """The uninterrupted runs on 1 and 2 ranks, made once for the module: {np: (folder,
    wall time)}."""
    made = {}

    def reference(nprocs):
        if nprocs not in made:
            out = tmp_path_factory.mktemp(f"uninterrupted_np{nprocs}")
            t0 = time.time()
            run_job(out, "--var", f"geom={tiny_geometry}", *(MPI2 if nprocs == 2 else ()),
                    **HOW)
            made[nprocs] = (out, time.time() - t0)
        return made[nprocs]
    return reference


@DRAWN
@pytest.mark.parametrize("nprocs", [1, 2])
def test_job_killed_at_drawn_moments_gives_the_uninterrupted_run(references, tiny_geometry,
                                                                 tmp_path, nprocs):
    ref, wall = references(nprocs)
    extra = ("--var", f"geom={tiny_geometry}") + (MPI2 if nprocs == 2 else ())
    names = job_files(ref)

    def compare(out):
        return len(names), differences(ref, out, names)

    t0 = time.time()
    result = kill_trials(lambda out: job_cmd(out, *extra, **HOW),
                         lambda out: run_job(out, *extra, check=False, **HOW), compare,
                         KILLS[nprocs], 0.5 * wall, random.Random(SEED + nprocs), tmp_path,
                         f"np{nprocs}")
    report(f"valve_job on {nprocs} rank(s), {len(names)} files a run", *result, t0)


# the points where the driver has changed files, in the order it passes them in a piece
PHASES = ("restored", "ran", "copied", "state")


def killed_at(phase, piece, out, extra):
    """The job run with DMPVALVE_JOB_KILL: it SIGKILLs its own process group there."""
    env = mpi_env({"DMPVALVE_JOB_KILL": f"{phase}:{piece}"})
    res = subprocess.run(job_cmd(out, *extra, **HOW), cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=600, start_new_session=True)
    return res.returncode


def test_job_killed_at_every_phase_of_every_piece(references, tiny_geometry, tmp_path):
    """The moments the drawn kills rarely hit (a few milliseconds between lmp's end and the
    state's write): one job killed at each of the driver's phases of each piece in turn,
    12 kills, then resumed, gives the uninterrupted run's files."""
    ref, _ = references(1)
    extra = ("--var", f"geom={tiny_geometry}")
    out = tmp_path / "phases"
    kills = [(phase, piece) for piece in (1, 2, 3) for phase in PHASES]
    for phase, piece in kills:
        assert killed_at(phase, piece, out, extra) == -9, f"not killed at {phase}:{piece}"
    res = run_job(out, *extra, check=False, **HOW)
    bad = differences(ref, out)
    print(f"valve_job killed at {len(kills)} phases: {len(job_files(ref))} files compared, "
          f"{len(bad)} differ")
    assert res.returncode == 0 and not bad, f"{res.stderr}\n{bad}"


@pytest.fixture
def two_pieces(references, tiny_geometry, tmp_path):
    """A job stopped (killed) right after its second piece counted as done: (folder, the
    job's extra options)."""
    references(1)
    extra = ("--var", f"geom={tiny_geometry}")
    out = tmp_path / "two"
    assert killed_at("state", 2, out, extra) == -9
    return out, extra


def one_line_error(res, *words):
    err = res.stderr.strip()
    assert res.returncode == 1 and "Traceback" not in err and len(err.splitlines()) == 1, err
    for w in words:
        assert w in err, err
    return err


def test_torn_state_names_the_file_and_the_ways_on(references, two_pieces):
    """job/state.json cut in half (a torn write, a full disk): one line naming it, --recover
    and a fresh start; nothing changed; --recover then finishes the run as if never
    interrupted."""
    out, extra = two_pieces
    state = out / "job" / "state.json"
    state.write_bytes(state.read_bytes()[:len(state.read_bytes()) // 2])
    before = {f: os.path.getsize(out / f) for f in job_files(out)}
    res = run_job(out, *extra, check=False, **HOW)
    one_line_error(res, str(state), "is unreadable", "go on from piece 2", "--recover",
                   "start the folder again")
    assert {f: os.path.getsize(out / f) for f in job_files(out)} == before
    run_job(out, *extra, "--recover", **HOW)
    assert not differences(references(1)[0], out)


def test_damaged_restart_copy_goes_back_one_piece(references, two_pieces):
    """A byte of piece 2's restart copy changed: named, and --recover goes on from piece 1
    (its copy still checks out), cutting piece 2's output, to the uninterrupted run."""
    out, extra = two_pieces
    copy = out / "job" / "piece0002.valve.restart"
    data = bytearray(copy.read_bytes())
    data[len(data) // 2] ^= 0xFF
    copy.write_bytes(bytes(data))
    res = run_job(out, *extra, check=False, **HOW)
    one_line_error(res, str(copy), "does not match the SHA-256", "go on from piece 1",
                   "--recover", "start the folder again")
    run_job(out, *extra, "--recover", **HOW)
    assert not differences(references(1)[0], out)


def test_no_good_piece_is_named_never_a_restart_from_zero(two_pieces):
    out, extra = two_pieces
    (out / "job" / "state.json").write_text("{")
    for record in (out / "job").glob("piece*.json"):
        record.write_text("")
    res = run_job(out, *extra, "--recover", check=False, **HOW)
    one_line_error(res, "is unreadable", "no finished piece can be proven good",
                   "start the folder again")
    assert (out / "valve.dump").stat().st_size > 0       # nothing removed


def test_a_gap_in_a_finished_run_is_an_error(references, tiny_geometry, tmp_path):
    """A finished run whose valve_thermo.txt lost a row in the middle (same length: a row
    moved later) is not reported finished: one line naming the file and the gap."""
    ref, _ = references(1)
    out = tmp_path / "gap"
    shutil.copytree(ref, out)
    series = out / "valve_thermo.txt"
    lines = series.read_text().splitlines(keepends=True)
    rows = [k for k, ln in enumerate(lines) if not ln.startswith("#")]
    k = rows[len(rows) // 2]
    lines[k] = lines[k].replace(lines[k].split()[0], "9" * len(lines[k].split()[0]), 1)
    series.write_text("".join(lines))
    res = run_job(out, "--var", f"geom={tiny_geometry}", check=False, **HOW)
    one_line_error(res, str(series), "the rows jump to t = ", "are missing")


# --- the sweep ------------------------------------------------------------------------
SWEEP_KILLS = 6
SWEEP_EPS = ("1e-16", "1e-05")


def sweep_cmd(out, geom, eps=SWEEP_EPS):
    return [sys.executable, "-m", "analysis.sweep", "--out", str(out), "--geom", str(geom),
            "--preset", "tiny", "--time", "0.002", "--eps", *eps, "--nframes", "4",
            "--jobs", "1", "--no-report", "--quiet"]


def run_sweep(out, geom):
    return subprocess.run(sweep_cmd(out, geom), cwd=ROOT, env=mpi_env(), capture_output=True,
                          text=True, timeout=600)


def sweep_results(out):
    """Per run folder, what the run gives: every file as written, but done.json without its
    wall time and command.txt, done.json and the log with the sweep's folder named OUT."""
    res = {}
    for run in sorted(os.listdir(out)):
        folder = os.path.join(out, run)
        if not os.path.isdir(folder):
            continue
        for name in sorted(os.listdir(folder)):
            path = os.path.join(folder, name)
            if name == "log.lammps":
                res[f"{run}/{name}"] = normal_log(path, out)
                continue
            with open(path, "rb") as fh:
                data = fh.read()
            if name in ("done.json", "command.txt"):
                data = data.replace(str(out).encode(), b"OUT")
            if name == "done.json":
                data = json.loads(data)
                data.pop("wall_s")
            res[f"{run}/{name}"] = data
    return res


def mixed_folders(out):
    """Run folders without done.json that hold a file older than the attempt's copy of the
    deck (the first file an attempt writes), or files but no deck: a mix of attempts."""
    mixed = []
    for run in os.listdir(out):
        folder = os.path.join(out, run)
        if not os.path.isdir(folder) or os.path.exists(os.path.join(folder, "done.json")):
            continue
        files = os.listdir(folder)
        deck = os.path.join(folder, "valve.in")
        if files and not os.path.exists(deck):
            mixed.append(f"{run}: {sorted(files)} without its deck")
        elif files:
            born = os.path.getmtime(deck)
            old = [f for f in files if os.path.getmtime(os.path.join(folder, f)) < born]
            if old:
                mixed.append(f"{run}: {old} older than its deck")
    return mixed


@DRAWN
def test_sweep_killed_at_drawn_moments_gives_the_uninterrupted_sweep(plugin_built,
                                                                     tiny_geometry, tmp_path):
    ref = tmp_path / "uninterrupted"
    t0 = time.time()
    assert run_sweep(ref, tiny_geometry).returncode == 0
    wall = time.time() - t0
    want = sweep_results(ref)
    mixes = []

    def make_cmd(out):
        if out.exists():
            mixes.extend(mixed_folders(out))
        return sweep_cmd(out, tiny_geometry)

    def compare(out):
        mixes.extend(mixed_folders(out))
        got = sweep_results(out)
        bad = sorted(k for k in set(want) | set(got) if want.get(k) != got.get(k))
        return len(want), bad

    result = kill_trials(make_cmd, lambda out: run_sweep(out, tiny_geometry), compare,
                         SWEEP_KILLS, 0.6 * wall, random.Random(SEED), tmp_path, "sweep")
    assert not mixes, f"run folders holding two attempts after a kill: {mixes}"
    report(f"analysis.sweep, {len(want)} files", *result, t0)


def test_sweep_attempt_starts_in_an_empty_folder(plugin_built, tiny_geometry, tmp_path):
    """A folder that a killed attempt left (its dumps, log, series and analysis, no
    done.json): the next attempt clears it before it starts, so that when its lmp is
    writing (killed then, at its log's first bytes) the folder holds one attempt's files."""
    out = tmp_path / "sweep"
    folder = out / "eps_1e-16"
    folder.mkdir(parents=True)
    for name in ("valve.dump", "valve_sph.dump", "valve_thermo.txt", "log.lammps",
                 "valve_agglomerates.csv", "done.json.tmp", "valve.in"):
        (folder / name).write_text("an earlier attempt\n")
    old = time.time() - 60
    for f in folder.iterdir():
        os.utime(f, (old, old))
    proc = subprocess.Popen(sweep_cmd(out, tiny_geometry, ("1e-16",)),
                            cwd=ROOT, env=mpi_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 120
        while time.time() < deadline and proc.poll() is None:
            log = folder / "log.lammps"
            if log.exists() and log.stat().st_mtime > old + 1 and log.stat().st_size > 0:
                break
            time.sleep(0.01)
    finally:
        kill_session(proc.pid)
        proc.wait()
    assert not mixed_folders(out)
    assert "an earlier attempt" not in "".join(
        f.read_text(errors="replace") for f in folder.iterdir() if f.stat().st_size < 1e6)


def test_sweep_torn_done_json_is_named(plugin_built, tiny_geometry, tmp_path):
    out = tmp_path / "sweep"
    (out / "eps_1e-16").mkdir(parents=True)
    (out / "eps_1e-16" / "done.json").write_text('{"params": {"pre')
    res = run_sweep(out, tiny_geometry)
    err = res.stderr.strip()
    assert res.returncode == 2 and "Traceback" not in err and len(err.splitlines()) == 1, err
    assert "done.json is unreadable" in err and "remove it" in err
