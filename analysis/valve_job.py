"""A long valve run in restartable pieces, for batch systems: resumes after a kill.

    /usr/bin/python3 -m analysis.valve_job --out results/paper --time 15 --np 64 \\
        --walltime 86000 --var preset=paper --var eps=1e-6

runs inputs/valve.in up to --time in pieces of --piece simulated seconds, each piece
continuing from the restart file of the one before (-var continue yes) with its frames and
rows spaced over the whole run (-var total). After each piece the driver keeps a copy of
the restart file and writes OUT/job/state.json (atomically): the time and step reached.

Started again on the same --out, it goes on from the last finished piece. A piece that was
killed (wall time, node failure, scancel) left frames and rows past that point in the
outputs: they are cut away before the piece runs again, so the outputs are those of a run
that was never interrupted. Before each piece it checks that the piece fits in what is
left of --walltime (the longest piece so far, plus --margin); if not, it stops with exit
code 3, "resubmit", which examples/cluster/valve_job.slurm turns into a new job. When the
run is complete it writes the figures and summary (analysis.valve_plots) and exits 0.
Exit codes: 0 complete, 3 stopped for the wall time (resubmit), 1 a piece failed, 2 usage.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

from dmpvalve.paths import ROOT, VALVE_DECK
from dmpvalve import lmp
from analysis.cli import positive, var_option

RESUBMIT = 3
STATE_VERSION = 1
# the outputs a piece appends to, and how to cut them back to a step
DUMPS = ("valve.dump", "valve_sph.dump")
SERIES = "valve_thermo.txt"


class JobError(RuntimeError):
    pass


def parse_var(text):
    key, value = var_option(text)
    if key in ("out", "time", "total", "restart", "continue", "dmp_root"):
        raise argparse.ArgumentTypeError(
            f"--var {key}=...: valve_job sets '{key}' itself; use --out/--time instead")
    return key, value


def write_json_atomic(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(data, fh, indent=1, sort_keys=True)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def copy_atomic(src, dst):
    tmp = dst + ".tmp"
    shutil.copyfile(src, tmp)
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, dst)


def truncate_dump(path, step):
    """Cuts a LAMMPS text dump after its last frame at or before step (the frames of a
    killed piece, the last one perhaps torn); returns the number of frames removed."""
    if not os.path.isfile(path):
        return 0
    cut, removed, frame_start = None, 0, 0
    with open(path, "rb") as fh:
        pos = 0
        expect_step = False
        for line in fh:
            if expect_step:
                # a frame past step, or one torn inside its timestep line by the kill
                torn = not line.endswith(b"\n") or not line.strip().isdigit()
                if torn or int(line) > step:
                    removed += 1
                    if cut is None:
                        cut = frame_start
                expect_step = False
            elif line.startswith(b"ITEM: TIMESTEP"):
                frame_start = pos
                expect_step = True
            pos += len(line)
    if cut is not None:
        with open(path, "r+b") as fh:
            fh.truncate(cut)
    return removed


def truncate_series(path, t_done):
    """Drops the rows of valve_thermo.txt after time t_done (rows are step*dt printed to 6
    digits, and nrows of them span the run: the next row is far beyond the rounding)."""
    if not os.path.isfile(path):
        return 0
    with open(path) as fh:
        lines = fh.readlines()
    # everything after the last row at or before t_done goes, the title line that the
    # interrupted piece wrote included (the piece that runs again writes its own)
    last = -1
    for k, ln in enumerate(lines):
        if ln.strip() and not ln.startswith("#"):
            if float(ln.split()[0]) > t_done * (1 + 1e-5) + 1e-12:
                break
            last = k
    keep = lines[:last + 1] if last >= 0 else [ln for ln in lines if ln.startswith("#")][:1]
    if len(keep) != len(lines):
        with open(path + ".tmp", "w") as fh:
            fh.writelines(keep)
        os.replace(path + ".tmp", path)
    return len(lines) - len(keep)


class Job:
    def __init__(self, args):
        self.args = args
        self.out = os.path.abspath(args.out)
        self.jobdir = os.path.join(self.out, "job")
        self.state_path = os.path.join(self.jobdir, "state.json")
        self.restart_copy = os.path.join(self.jobdir, "valve.restart")
        self.params = {"vars": dict(args.var), "piece": args.piece}

    def say(self, msg):
        if not self.args.quiet:
            print(f"[valve_job] {msg}", flush=True)

    def load_state(self):
        if not os.path.isfile(self.state_path):
            if any(os.path.exists(os.path.join(self.out, f)) for f in DUMPS + (SERIES,)):
                raise JobError(f"{self.out} holds valve outputs that valve_job did not write "
                               "(no job/state.json); give another --out or remove them")
            # written before the first piece, so that outputs without a state are foreign
            state = {"version": STATE_VERSION, "time_done": 0.0, "step": 0, "pieces": 0,
                     "params": self.params, "piece_wall": []}
            write_json_atomic(self.state_path, state)
            return state
        with open(self.state_path) as fh:
            state = json.load(fh)
        if state.get("version") != STATE_VERSION:
            raise JobError(f"{self.state_path} has format {state.get('version')}, this "
                           f"valve_job reads {STATE_VERSION}; start a new --out")
        if state["params"]["vars"] != self.params["vars"]:
            raise JobError(f"{self.out} was started with --var {state['params']['vars']}, "
                           f"now {self.params['vars']}; a run cannot change its parameters "
                           "half-way: give the same --var options or another --out")
        return state

    def restore(self, state):
        """Brings the outputs back to the last finished piece."""
        if state["pieces"] == 0:
            # a first piece that was killed: nothing to continue from, start afresh
            gone = [f for f in DUMPS + (SERIES, "valve.restart", "valve_run.txt")
                    if os.path.exists(os.path.join(self.out, f))]
            for f in gone:
                os.remove(os.path.join(self.out, f))
            if gone:
                self.say(f"the first piece was interrupted: starting again ({', '.join(gone)} "
                         "removed)")
            return
        copy_atomic(self.restart_copy, os.path.join(self.out, "valve.restart"))
        cut = sum(truncate_dump(os.path.join(self.out, f), state["step"]) for f in DUMPS)
        rows = truncate_series(os.path.join(self.out, SERIES), state["time_done"])
        if cut or rows:
            self.say(f"a piece after t = {state['time_done']:g} s was interrupted: removed "
                     f"{cut} dump frames and {rows} series rows written after step "
                     f"{state['step']}")

    def variables(self, t_end, first):
        """The deck's -var options of a piece; of --var given twice, the first (as lmp)."""
        v = {"out": self.out, "time": repr(t_end), "total": repr(self.args.time),
             "restart": "yes", "continue": "no" if first else "yes"}
        for k, val in self.args.var:
            v.setdefault(k, val)
        return v

    def run_piece(self, state):
        a = self.args
        k = state["pieces"] + 1
        t_end = min(state["time_done"] + a.piece, a.time)
        if a.time - t_end < 1e-9 * a.time:
            t_end = a.time
        log = os.path.join(self.jobdir, f"log.piece{k:04d}.lammps")
        self.say(f"piece {k}: t = {state['time_done']:g} -> {t_end:g} s of {a.time:g}")
        t0 = time.time()
        res = lmp.run(VALVE_DECK, self.variables(t_end, first=state["pieces"] == 0),
                      nprocs=a.np, lmp=a.lmp, log=log, mpirun=a.mpirun,
                      always_mpirun=a.mpirun_always, cwd=self.out, check=False)
        wall = time.time() - t0
        text = res.stdout + res.stderr
        if os.path.isfile(log):
            with open(log) as fh:
                text += fh.read()
        summ = lmp.summary(text, "VALVE")
        if res.returncode != 0 or summ is None:
            errors = lmp.error_lines(text)
            raise JobError(f"piece {k} failed (exit {res.returncode}); {' / '.join(errors)}; "
                           f"see {log}. Fix it and start valve_job again: it goes on from "
                           f"t = {state['time_done']:g} s")
        copy_atomic(os.path.join(self.out, "valve.restart"), self.restart_copy)
        state.update(time_done=t_end, step=int(summ["steps"]), pieces=k)
        state["piece_wall"].append(round(wall, 3))
        write_json_atomic(self.state_path, state)
        self.say(f"piece {k} done in {wall:.1f} s (step {state['step']})")

    def fits(self, state, started):
        a = self.args
        if a.walltime is None:
            return True
        need = max(state["piece_wall"][-3:] or [0.0]) + a.margin
        left = a.walltime - (time.time() - started)
        return need < left

    def run(self):
        started = time.time()
        os.makedirs(self.jobdir, exist_ok=True)
        state = self.load_state()
        if state["time_done"] > self.args.time * (1 + 1e-12):
            raise JobError(f"{self.out} is at t = {state['time_done']:g} s, past --time "
                           f"{self.args.time:g}")
        self.restore(state)
        while state["time_done"] < self.args.time * (1 - 1e-12):
            if not self.fits(state, started):
                self.say(f"stopping at t = {state['time_done']:g} s: the next piece may not "
                         "fit in the wall time left; resubmit to go on")
                return RESUBMIT
            self.run_piece(state)
        self.say(f"complete: t = {state['time_done']:g} s in {state['pieces']} pieces")
        if not self.args.no_analysis:
            self.say("figures and summary: analysis.valve_plots")
            res = subprocess.run([sys.executable, "-m", "analysis.valve_plots", self.out],
                                 cwd=ROOT)
            if res.returncode != 0:
                raise JobError("analysis.valve_plots failed (the run itself is complete)")
        return 0


def default_np():
    for name in ("SLURM_NTASKS", "SLURM_NPROCS", "PBS_NP"):
        if os.environ.get(name, "").isdigit():
            return int(os.environ[name])
    return 1


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 2)[2])
    ap.add_argument("--out", required=True, help="output folder (created; one run per folder)")
    ap.add_argument("--time", type=positive, required=True, help="simulated time of the run [s]")
    ap.add_argument("--piece", type=positive, default=0.25,
                    help="simulated time per piece [s] (default 0.25: at most that is lost "
                         "to a kill)")
    ap.add_argument("--var", type=parse_var, action="append", default=[],
                    metavar="NAME=VALUE", help="an lmp -var option of inputs/valve.in")
    ap.add_argument("--np", type=int, default=default_np(),
                    help="MPI ranks (default SLURM_NTASKS, else 1)")
    ap.add_argument("--mpirun", default=os.environ.get("DMPVALVE_MPIRUN", "mpirun"),
                    help="MPI launcher, e.g. 'srun' or 'mpirun --oversubscribe' "
                         "(default DMPVALVE_MPIRUN, else mpirun)")
    ap.add_argument("--mpirun-always", action="store_true",
                    help="use the launcher on one rank too")
    ap.add_argument("--lmp", default=lmp.default_lmp(),
                    help="LAMMPS binary (default DMPVALVE_LMP, else lmp)")
    ap.add_argument("--walltime", type=positive,
                    help="seconds this job may run; stop with exit 3 before a piece that "
                         "may not fit")
    ap.add_argument("--margin", type=float, default=120.0,
                    help="seconds kept free at the end of --walltime (default 120)")
    ap.add_argument("--no-analysis", action="store_true", help="skip analysis.valve_plots")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    if a.np < 1:
        ap.error(f"--np must be >= 1, got {a.np}")
    return a


def main(argv=None):
    args = parse_args(argv)
    try:
        return Job(args).run()
    except JobError as exc:
        print(f"valve_job: {exc}", file=sys.stderr, flush=True)
        return 1


if __name__ == "__main__":
    sys.exit(main())
