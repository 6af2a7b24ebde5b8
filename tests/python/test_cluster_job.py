"""The cluster job (analysis.valve_job, examples/cluster/valve_job.slurm): a run in pieces
that is killed mid-piece, or stopped for its wall time, and resumed gives the outputs of a
run that was never interrupted, byte for byte."""
import json
import os
import signal
import stat
import subprocess
import sys
import time

import pytest

from analysis import run_check, valve_job
from conftest import LMP, PLUGIN, ROOT, mpi_env

TIME, PIECE = 0.006, 0.0015          # tiny preset: 4 pieces of about 110 steps
VARS = ["preset=tiny", "nframes=40", "nrows=40", "dumpfmt=%.17g"]
OUTPUTS = ("valve.dump", "valve_sph.dump", "valve_thermo.txt")


def job_cmd(out, *extra, time=TIME, piece=PIECE, variables=VARS):
    cmd = [sys.executable, "-m", "analysis.valve_job", "--out", str(out), "--time", str(time),
           "--piece", str(piece), "--lmp", LMP, "--no-analysis", "--quiet",
           "--var", f"dmp_plugin={PLUGIN}"]
    for v in variables:
        cmd += ["--var", v]
    return cmd + list(extra)


def run_job(out, *extra, check=True, **how):
    """valve_job to the end (`how`: job_cmd's time, piece and variables)."""
    res = subprocess.run(job_cmd(out, *extra, **how), cwd=ROOT, env=mpi_env(),
                         capture_output=True, text=True, timeout=600)
    if check and res.returncode != 0:
        raise AssertionError(f"valve_job failed ({res.returncode}):\n{res.stdout}\n{res.stderr}")
    return res


def frame_steps(dump):
    with open(dump) as fh:
        lines = fh.read().splitlines()
    return [int(lines[k + 1]) for k, ln in enumerate(lines) if ln == "ITEM: TIMESTEP"]


def session_members(sid):
    """Live processes of session sid (mpirun puts each rank in a process group of its own,
    so killing the job's group is not enough: a batch system ends the whole session)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == sid and fields[0] != "Z":     # session id, not a zombie
            pids.append(int(entry))
    return pids


def kill_session(sid, timeout=30):
    deadline = time.time() + timeout
    while time.time() < deadline:
        pids = session_members(sid)
        if not pids:
            return
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        time.sleep(0.05)
    raise AssertionError(f"processes of session {sid} survive SIGKILL: {session_members(sid)}")


def state(out):
    with open(os.path.join(out, "job", "state.json")) as fh:
        return json.load(fh)


MPI2 = ("--np", "2", "--mpirun", "mpirun --oversubscribe")


@pytest.fixture(scope="module")
def straight(plugin_built, tiny_geometry, tmp_path_factory):
    """The reference: the same pieces, never interrupted."""
    out = tmp_path_factory.mktemp("straight")
    run_job(out, "--var", f"geom={tiny_geometry}")
    return out


@pytest.fixture(scope="module")
def straight_np2(plugin_built, tiny_geometry, tmp_path_factory):
    out = tmp_path_factory.mktemp("straight_np2")
    run_job(out, "--var", f"geom={tiny_geometry}", *MPI2)
    return out


def assert_same_outputs(a, b):
    for name in OUTPUTS:
        with open(os.path.join(a, name), "rb") as fa, open(os.path.join(b, name), "rb") as fb:
            assert fa.read() == fb.read(), f"{name} differs between {a} and {b}"


def test_pieces_make_one_run(straight):
    s = state(straight)
    assert s["pieces"] == 4 and s["time_done"] == pytest.approx(TIME)
    steps = frame_steps(os.path.join(straight, "valve.dump"))
    # frames spaced over the whole run, not over each piece, and the last step dumped once
    assert steps == sorted(set(steps))
    gaps = set(b - a for a, b in zip(steps[:-2], steps[1:-1]))
    assert len(gaps) == 1, f"frame spacing changes between pieces: {steps}"
    assert steps[-1] == s["step"]
    with open(os.path.join(straight, "valve_thermo.txt")) as fh:
        times = [float(ln.split()[0]) for ln in fh if not ln.startswith("#")]
    assert times == sorted(set(times)) and times[-1] <= TIME * (1 + 1e-5)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_killed_mid_piece_and_resumed_is_the_uninterrupted_run(request, tiny_geometry, tmp_path,
                                                               nprocs):
    """SIGKILL to the whole job (driver, mpirun, every rank: the session) while the third
    piece writes frames; started again, it cuts them and gives the uninterrupted run's
    files."""
    straight = request.getfixturevalue("straight" if nprocs == 1 else "straight_np2")
    mpi = MPI2 if nprocs == 2 else ()
    out = tmp_path / "killed"
    proc = subprocess.Popen(job_cmd(out, "--var", f"geom={tiny_geometry}", *mpi), cwd=ROOT,
                            env=mpi_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    dump = out / "valve.dump"
    killed_at = None
    deadline = time.time() + 300
    try:
        # kill the whole job (driver, lmp) once piece 3 has written a frame past its start
        while time.time() < deadline and proc.poll() is None:
            try:
                s = state(out)
            except (OSError, ValueError):
                s = None
            if s and s["pieces"] == 2 and dump.exists():
                steps = frame_steps(dump)
                if steps and steps[-1] > s["step"]:
                    kill_session(proc.pid)
                    killed_at = (s["step"], steps[-1])
                    break
            time.sleep(0.01)
    finally:
        kill_session(proc.pid)
        proc.wait()
    assert killed_at, "the job ended before it could be killed mid-piece"
    assert state(out)["pieces"] == 2
    run_job(out, "--var", f"geom={tiny_geometry}", *mpi)
    assert state(out)["pieces"] == 4
    assert_same_outputs(straight, out)


def test_wall_time_stop_then_resubmit(straight, tiny_geometry, tmp_path):
    """A wall time of 1.5 pieces (as the uninterrupted run measured its first one): the
    first piece starts, the second would not fit (the driver has used a piece and expects
    another), so it stops with exit 3 and the next job finishes the run."""
    out = tmp_path / "walltime"
    wall = 1.5 * state(straight)["piece_wall"][0]
    first = run_job(out, "--var", f"geom={tiny_geometry}", "--walltime", f"{wall:.3f}",
                    "--margin", "0", check=False)
    assert first.returncode == valve_job.RESUBMIT, first.stdout + first.stderr
    assert state(out)["pieces"] == 1          # one piece, then no time for the next
    run_job(out, "--var", f"geom={tiny_geometry}")
    assert_same_outputs(straight, out)


def test_changed_parameters_are_refused(straight, tiny_geometry):
    res = run_job(straight, "--var", f"geom={tiny_geometry}", "--var", "eps=1e-7", check=False)
    assert res.returncode == 1
    assert "cannot change its parameters" in res.stderr


def test_foreign_outputs_are_refused(plugin_built, tmp_path):
    (tmp_path / "valve.dump").write_text("ITEM: TIMESTEP\n0\n")
    res = run_job(tmp_path, check=False)
    assert res.returncode == 1 and "valve_job did not write" in res.stderr


FRAME = "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp ff pp\n0 1\n0 1\n" \
    "0 1\nITEM: ATOMS id\n1\n"


@pytest.mark.parametrize("steps, problem", [
    ((0, 10, 20, 25), None),
    ((0, 20, 25), "the frames jump from step 0 to 20; the frame of step 10 is missing"),
    ((0, 10, 10, 20, 25), "the frame of step 10 again"),
    ((0, 10, 20), "ends at the frame of step 20; the frames up to step 25 are missing"),
    ((0, 10, 20, 25, 30), "a frame of step 30 past the run's last, step 25"),
])
def test_frame_check_names_the_gap(tmp_path, steps, problem):
    """run_check.check_frames on made-up dumps: frames every 10 steps and the last, 25."""
    dump = tmp_path / "d.dump"
    dump.write_text("".join(FRAME.format(s) for s in steps))
    found = run_check.check_frames(str(dump), 25, 10)
    assert (found is None) if problem is None else (problem in found and str(dump) in found)


def test_frame_check_finds_a_torn_frame(tmp_path):
    dump = tmp_path / "d.dump"
    dump.write_text(FRAME.format(0) + FRAME.format(10)[:-3])
    assert "the frame of step 10 is torn" in run_check.check_frames(str(dump), 10, 10)


@pytest.mark.parametrize("times, problem", [
    ((0, 0.001, 0.002), None),
    ((0, 0.002), "the rows jump to t = 0.002 s; the rows from t = 0.001 s (step 10)"),
    ((0, 0.001, 0.001, 0.002), "a row at t = 0.001 s again"),
    ((0, 0.001), "the rows up to t = 0.002 s (step 25) are missing"),
])
def test_row_check_names_the_gap(tmp_path, times, problem):
    """run_check.check_rows on made-up series: a row every 10 steps of 1e-4 s to step 25,
    each piece's title line between."""
    series = tmp_path / "s.txt"
    series.write_text("".join(f"# time Q\n{t:.6g} 1\n" for t in times))
    found = run_check.check_rows(str(series), 25, 10, 1e-4)
    assert (found is None) if problem is None else (problem in found and str(series) in found)


def _fake_slurm(bindir, left):
    """squeue answering `left` for the time left, sbatch recording its arguments."""
    bindir.mkdir()
    for name, body in (("squeue", f'echo "{left}"'),
                       ("sbatch", f'echo "$@" >> {bindir}/sbatch.calls; '
                                  f'echo "COUNT=$DMPVALVE_JOB_COUNT" >> {bindir}/sbatch.calls')):
        p = bindir / name
        p.write_text(f"#!/bin/bash\n{body}\n")
        p.chmod(p.stat().st_mode | stat.S_IXUSR)


def test_slurm_template_resubmits_then_completes(straight, tiny_geometry, tmp_path):
    """The job script under a fake Slurm: a job with 1 s left runs one piece and submits
    itself again after this job; run again without Slurm it completes, with its figures.
    A margin of 0.9 s lets the first piece start (it needs 0.9 of the 1 s left) and stops
    the second whatever the machine's speed (it would need the first's time plus 0.9 s
    after that time has gone by; with no margin a piece under 0.5 s let a second one run)."""
    out = tmp_path / "slurm"
    bindir = tmp_path / "bin"
    _fake_slurm(bindir, "00:01")
    env = mpi_env()
    env.update(PATH=f"{bindir}:{env['PATH']}", SLURM_JOB_ID="4242", SLURM_NTASKS="1",
               DMPVALVE_ROOT=ROOT, DMPVALVE_OUT=str(out), DMPVALVE_TIME=str(TIME),
               DMPVALVE_PIECE=str(PIECE), DMPVALVE_LMP=LMP, DMPVALVE_PLUGIN=PLUGIN,
               DMPVALVE_PYTHON=sys.executable, DMPVALVE_MPIRUN="mpirun --oversubscribe",
               DMPVALVE_MARGIN="0.9",
               DMPVALVE_VARS=" ".join(VARS + [f"geom={tiny_geometry}"]))
    script = os.path.join(ROOT, "examples", "cluster", "valve_job.slurm")
    res = subprocess.run(["bash", script], env=env, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    calls = (bindir / "sbatch.calls").read_text()
    assert "--dependency=afterany:4242" in calls and script in calls and "COUNT=2" in calls
    assert state(out)["pieces"] == 1
    # the next job: no Slurm here, so plain mpirun on one rank, through to the figures
    for k in ("SLURM_JOB_ID", "SLURM_NTASKS"):
        env.pop(k)
    env["DMPVALVE_NP"] = "1"
    res = subprocess.run(["bash", script], env=env, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    assert_same_outputs(straight, out)
    assert (out / "valve_summary.csv").exists() and (out / "valve_series.png").exists()


def test_template_refuses_a_missing_plugin(tmp_path):
    env = mpi_env()
    env.update(DMPVALVE_ROOT=ROOT, DMPVALVE_OUT=str(tmp_path), DMPVALVE_PLUGIN="/nonexistent.so")
    res = subprocess.run(["bash", os.path.join(ROOT, "examples", "cluster", "valve_job.slurm")],
                         env=env, capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "build it on the login node" in res.stderr
