"""A long valve run in restartable pieces, for batch systems: resumes after a kill.

    /usr/bin/python3 -m analysis.valve_job --out results/paper --time 15 --np 64 \\
        --walltime 86000 --var preset=paper --var eps=1e-6

runs inputs/valve.in up to --time in pieces of --piece simulated seconds, each piece
continuing from the restart file of the one before (-var continue yes) with its frames and
rows spaced over the whole run (-var total).

After each piece the driver fsyncs the outputs, keeps copies of the restart file and of the
run record (job/pieceNNNN.valve.restart, job/pieceNNNN.valve_run.txt, with their SHA-256)
and then writes OUT/job/state.json atomically: the time and step reached, the copies, and
the byte length of every output the pieces append to (both dumps, valve_thermo.txt) and of
every piece's log. That one write is the moment a piece counts as done; the state moves
with the outputs it describes (a copy for piece N never replaces the one the state names).

Started again on the same --out, it first brings the folder back to exactly what the state
describes: a killed piece's bytes are cut from the appended outputs (to the recorded
length), its log and copies are removed, the restart file and run record are put back
from the checked copies; then it runs the next piece. Whenever the kill came, the outputs
are then those of a run that was never interrupted. Before it reports a finished run it
checks that the rows and frames cover the whole run once each (analysis.run_check).

A damaged job/state.json or restart copy (a torn write, a full disk) stops it with one line
naming the file and the two ways on: --recover, which goes on from the last piece whose
record (job/pieceNNNN.json) and copies check out, or starting the folder again.

Before each piece it checks that the piece fits in what is left of --walltime (the longest
piece so far, plus --margin); if not, it stops with exit code 3, "resubmit", which
examples/cluster/valve_job.slurm turns into a new job. When the run is complete it writes
the figures and summary (analysis.valve_plots) and exits 0.
Exit codes: 0 complete, 3 stopped for the wall time (resubmit), 1 a piece failed or the
folder cannot go on (the message says why and what to do), 2 usage.
"""
import argparse
import glob
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

from dmpvalve.paths import ROOT, VALVE_DECK
from dmpvalve import lmp
from analysis import run_check
from analysis.cli import positive, var_option
from analysis.run_record import read_run_record

RESUBMIT = 3
STATE_VERSION = 2
# the outputs each piece appends to: cut back to the state's byte lengths
APPENDED = run_check.DUMPS + (run_check.SERIES,)
# the outputs each piece writes anew: put back from the state's copies
RESTART, RECORD = "valve.restart", "valve_run.txt"
COPIED = (RESTART, RECORD)
PIECE_FILE = re.compile(r"(?:log\.)?piece(\d{4})[.]")
# fault injection for the kill tests: DMPVALVE_JOB_KILL=PHASE:PIECE SIGKILLs the driver's
# process group at that point of that piece (phases: see Job.at)
KILL_AT = os.environ.get("DMPVALVE_JOB_KILL", "")


class JobError(RuntimeError):
    pass


def parse_var(text):
    key, value = var_option(text)
    if key in ("out", "time", "total", "restart", "continue", "overwrite", "dmp_root"):
        raise argparse.ArgumentTypeError(
            f"--var {key}=...: valve_job sets '{key}' itself; use --out/--time instead")
    return key, value


def fsync_path(path):
    """Flushes a file (or a folder's entries) to the disk: a node that fails right after a
    piece must not leave a state describing bytes that never reached it."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_json_atomic(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(data, fh, indent=1, sort_keys=True)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    fsync_path(os.path.dirname(path))


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def copy_atomic(src, dst):
    """Copies src to dst through dst.tmp (fsynced, renamed): dst is whole or absent."""
    tmp = dst + ".tmp"
    shutil.copyfile(src, tmp)
    fsync_path(tmp)
    os.replace(tmp, dst)
    fsync_path(os.path.dirname(dst))


def read_json(path):
    """The dict in a JSON file; ValueError (with the reason) when it is torn or not one."""
    try:
        with open(path, "rb") as fh:
            data = json.loads(fh.read().decode())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ValueError(f"{type(exc).__name__}: {exc}") from None
    if not isinstance(data, dict):
        raise ValueError("not a JSON object")
    return data


def check_state(state):
    """ValueError when a parsed state lacks a field or holds one of the wrong kind."""
    kinds = {"version": int, "time_done": (int, float), "step": int, "pieces": int,
             "params": dict, "piece_wall": list, "sizes": dict, "copies": dict}
    for key, kind in kinds.items():
        if not isinstance(state.get(key), kind):
            raise ValueError(f"field '{key}' is missing or not a {kind}")
    return state


class Job:
    def __init__(self, args):
        self.args = args
        self.out = os.path.abspath(args.out)
        self.jobdir = os.path.join(self.out, "job")
        self.state_path = os.path.join(self.jobdir, "state.json")
        self.params = {"vars": dict(args.var), "piece": args.piece}

    def say(self, msg):
        if not self.args.quiet:
            print(f"[valve_job] {msg}", flush=True)

    def path(self, rel):
        return os.path.join(self.out, rel)

    def at(self, phase, piece):
        """A point where the driver has changed files (restored: the folder is as the
        state says, before piece N; ran: piece N's lmp ended; copied: its restart and
        record copies and job/pieceNNNN.json are written; state: job/state.json says
        piece N is done)."""
        if KILL_AT == f"{phase}:{piece}":
            os.killpg(os.getpgrp(), signal.SIGKILL)

    # --- the state and its records ------------------------------------------------------
    def piece_record(self, k):
        return os.path.join(self.jobdir, f"piece{k:04d}.json")

    def copy_name(self, k, name):
        return os.path.join("job", f"piece{k:04d}.{name}")

    def load_state(self):
        if not os.path.isfile(self.state_path):
            if glob.glob(os.path.join(self.jobdir, "piece*.json")):
                return self.damaged(f"{self.state_path} is missing")
            if any(os.path.exists(self.path(f)) for f in APPENDED):
                raise JobError(f"{self.out} holds valve outputs that valve_job did not write "
                               "(no job/state.json); give another --out or remove them")
            # written before the first piece, so that outputs without a state are foreign
            state = {"version": STATE_VERSION, "time_done": 0.0, "step": 0, "pieces": 0,
                     "params": self.params, "piece_wall": [], "sizes": {}, "copies": {}}
            write_json_atomic(self.state_path, state)
            return state
        try:
            state = read_json(self.state_path)
            if state.get("version") != STATE_VERSION:
                raise JobError(f"{self.state_path} has format {state.get('version')}, this "
                               f"valve_job reads {STATE_VERSION}; finish that run with the "
                               "valve_job that started it, or start a new --out")
            check_state(state)
        except ValueError as exc:
            return self.damaged(f"{self.state_path} is unreadable ({exc})")
        if state["params"]["vars"] != self.params["vars"]:
            raise JobError(f"{self.out} was started with --var {state['params']['vars']}, "
                           f"now {self.params['vars']}; a run cannot change its parameters "
                           "half-way: give the same --var options or another --out")
        bad = self.bad_copy(state)
        if bad:
            return self.damaged(bad)
        return state

    def bad_copy(self, state):
        """What is wrong with the copies a state names (None when each matches its
        SHA-256)."""
        for name in COPIED if state["pieces"] else ():
            copy = state["copies"].get(name)
            if not copy:
                return f"{self.state_path} names no copy of {name}"
            path = self.path(copy["file"])
            if not os.path.isfile(path):
                return f"{path} is missing"
            if sha256(path) != copy["sha256"]:
                return f"{path} does not match the SHA-256 that job/state.json recorded"
        return None

    def last_good(self):
        """The record of the last piece whose record reads, whose parameters are this run's,
        whose copies match their SHA-256 and whose outputs are at least as long as it says;
        None when there is none."""
        for path in sorted(glob.glob(os.path.join(self.jobdir, "piece*.json")), reverse=True):
            try:
                state = check_state(read_json(path))
            except ValueError:
                continue
            if (state["version"] != STATE_VERSION or
                    state["params"].get("vars") != self.params["vars"] or
                    os.path.basename(path) != os.path.basename(self.piece_record(
                        state["pieces"])) or self.bad_copy(state)):
                continue
            if all(os.path.isfile(self.path(f)) and os.path.getsize(self.path(f)) >= n
                   for f, n in state["sizes"].items()):
                return state
        return None

    def damaged(self, what):
        """--recover: the last good piece's record as the state; else a JobError naming
        the damage and the two ways on."""
        good = self.last_good()
        if good and self.args.recover:
            self.say(f"{what}: going on from piece {good['pieces']} (t = "
                     f"{good['time_done']:g} s), the last whose record and copies check out")
            write_json_atomic(self.state_path, good)
            return good
        fresh = f"start the folder again: remove {self.out} (or give another --out)"
        if good is None:
            raise JobError(f"{what}, and no finished piece can be proven good "
                           f"(job/piece*.json with matching copies): {fresh}")
        raise JobError(f"{what}: to go on from piece {good['pieces']} (t = "
                       f"{good['time_done']:g} s), the last whose record and restart copy "
                       f"check out, run valve_job again with --recover; or {fresh}")

    # --- bringing the folder back to the state ------------------------------------------
    def restore(self, state):
        """Brings the folder back to exactly what the state describes."""
        k = state["pieces"]
        for rel, n in state["sizes"].items():
            size = os.path.getsize(self.path(rel)) if os.path.isfile(self.path(rel)) else -1
            if size < n:
                raise JobError(
                    f"{self.path(rel)} is {max(size, 0)} bytes, shorter than the {n} that "
                    f"job/state.json recorded after piece {k}: finished pieces' output is "
                    f"lost; start the folder again: remove {self.out} (or give another --out)")
        cut = {}
        for rel, n in state["sizes"].items():
            if os.path.getsize(self.path(rel)) > n:
                cut[rel] = os.path.getsize(self.path(rel)) - n
                os.truncate(self.path(rel), n)
                fsync_path(self.path(rel))
        # what no finished piece wrote: a killed piece's outputs, log and copies
        stale = [f for f in APPENDED if f not in state["sizes"]]
        stale += [] if k else list(COPIED)
        for path in glob.glob(os.path.join(self.jobdir, "*")):
            m = PIECE_FILE.match(os.path.basename(path))
            if path.endswith(".tmp") or (m and int(m.group(1)) > k):
                stale.append(os.path.relpath(path, self.out))
        gone = [f for f in stale if os.path.exists(self.path(f))]
        for f in gone:
            os.remove(self.path(f))
        for name in COPIED if k else ():
            copy_atomic(self.path(state["copies"][name]["file"]), self.path(name))
        if cut or gone:
            what = [f"{n} bytes of {f}" for f, n in cut.items()] + gone
            self.say(f"after t = {state['time_done']:g} s (piece {k}) a piece was "
                     f"interrupted: removed {', '.join(what)}")

    # --- running ------------------------------------------------------------------------
    def variables(self, t_end, first):
        """The deck's -var options of a piece; of --var given twice, the first (as lmp).
        The first piece overwrites: the folder is the job's (load_state refuses foreign
        outputs), and what a killed first piece left is its own."""
        v = {"out": self.out, "time": repr(t_end), "total": repr(self.args.time),
             "restart": "yes", "continue": "no" if first else "yes",
             "overwrite": "yes" if first else "no"}
        for k, val in self.args.var:
            v.setdefault(k, val)
        return v

    def run_piece(self, state):
        a = self.args
        k = state["pieces"] + 1
        t_end = min(state["time_done"] + a.piece, a.time)
        if a.time - t_end < 1e-9 * a.time:
            t_end = a.time
        log = os.path.join("job", f"log.piece{k:04d}.lammps")
        self.say(f"piece {k}: t = {state['time_done']:g} -> {t_end:g} s of {a.time:g}")
        self.at("restored", k)
        t0 = time.time()
        res = lmp.run(VALVE_DECK, self.variables(t_end, first=state["pieces"] == 0),
                      nprocs=a.np, lmp=a.lmp, log=self.path(log), mpirun=a.mpirun,
                      always_mpirun=a.mpirun_always, cwd=self.out, check=False)
        wall = time.time() - t0
        text = res.stdout + res.stderr
        if os.path.isfile(self.path(log)):
            with open(self.path(log)) as fh:
                text += fh.read()
        summ = lmp.summary(text, "VALVE")
        if res.returncode != 0 or summ is None:
            errors = lmp.error_lines(text)
            raise JobError(f"piece {k} failed (exit {res.returncode}); {' / '.join(errors)}; "
                           f"see {self.path(log)}. Fix it and start valve_job again: it goes "
                           f"on from t = {state['time_done']:g} s")
        self.at("ran", k)
        self.commit(state, k, t_end, int(summ["steps"]), wall, log)

    def commit(self, state, k, t_end, step, wall, log):
        """Piece k's outputs made durable and copied, then the one atomic write of the state
        that makes it done; the copies of pieces before k - 1 go after that."""
        sizes = dict(state["sizes"])
        for rel in APPENDED + (log,):
            fsync_path(self.path(rel))
            sizes[rel] = os.path.getsize(self.path(rel))
        copies = {}
        for name in COPIED:
            rel = self.copy_name(k, name)
            copy_atomic(self.path(name), self.path(rel))
            copies[name] = {"file": rel, "sha256": sha256(self.path(rel))}
        new = dict(state, time_done=t_end, step=step, pieces=k, sizes=sizes, copies=copies,
                   piece_wall=state["piece_wall"] + [round(wall, 3)])
        # the record --recover reads when state.json is damaged (a record or copies of a
        # piece the state does not name yet are a killed piece's: restore() removes them)
        write_json_atomic(self.piece_record(k), new)
        self.at("copied", k)
        write_json_atomic(self.state_path, new)
        state.clear()
        state.update(new)
        self.at("state", k)
        # the copies of piece k - 1 stay, for --recover when piece k's are damaged
        for name in COPIED:
            old = self.path(self.copy_name(k - 2, name))
            if k > 2 and os.path.exists(old):
                os.remove(old)
        self.say(f"piece {k} done in {wall:.1f} s (step {step})")

    def check_complete(self, state):
        """The finished run's rows and frames cover it once each (a JobError naming the
        file and the gap when not)."""
        dt = read_run_record(self.out).get("dt")
        if not isinstance(dt, float):
            raise JobError(f"{self.path(RECORD)} has no time step 'dt': the run's record is "
                           f"damaged; start the folder again: remove {self.out}")
        problems = run_check.check(self.out, state["step"], dt, self.params["vars"],
                                   VALVE_DECK)
        if problems:
            raise JobError("the run reached its end but its outputs do not cover it once "
                           f"each: {'; '.join(problems)}")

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
        self.check_complete(state)
        self.say(f"complete: t = {state['time_done']:g} s in {state['pieces']} pieces, "
                 "rows and frames checked")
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
    ap.add_argument("--recover", action="store_true",
                    help="when job/state.json or its restart copy is damaged, go on from the "
                         "last piece whose record and copies check out")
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
