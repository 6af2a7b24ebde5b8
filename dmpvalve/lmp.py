"""One way to run LAMMPS: the command line, its environment, and what its output says.

    res = run(deck, {"res": 20, "out": folder})            # lmp -in deck -var ..., waited for
    proc = start(deck, variables, nprocs=2, log=path)       # the same, in the background
    summary(res.stdout, "POISEUILLE")                      # the deck's last summary line
    read_log(path)[-1]["loop"]                             # each run's loop time, breakdown

Every command is `[mpirun -np N] [prefix] lmp -in DECK -log LOG [-screen S] -var dmp_root
ROOT [-var dmp_plugin P] -var NAME VALUE ...`: the sweep, the cluster job, the benchmarks and
the tests all start LAMMPS through `command()`. LAMMPS keeps the first -var of a name, so a
caller's own `dmp_root` or `dmp_plugin` wins over the ones added here.

Which LAMMPS and plugin: `lmp=` and `plugin=` where given, else the environment's
DMPVALVE_LMP (default `lmp` on PATH) and DMPVALVE_PLUGIN (default: none passed, the deck's
own `${dmp_root}/build/dmpvalveplugin.so`); `mpirun=` else DMPVALVE_MPIRUN (default
`mpirun --oversubscribe`), used when nprocs > 1.
"""
import os
import re
import shlex
import subprocess

from dmpvalve.paths import BUILD, ROOT

DEFAULT_PLUGIN = os.path.join(BUILD, "dmpvalveplugin.so")
LOOP_RE = re.compile(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")


class LmpError(RuntimeError):
    """A LAMMPS run that failed; the message holds the command and the output's tail."""


def default_lmp():
    return os.environ.get("DMPVALVE_LMP", "lmp")


def default_plugin():
    """The plugin the environment asks for (DMPVALVE_PLUGIN), None for the deck's default."""
    return os.environ.get("DMPVALVE_PLUGIN")


def mpi_env(extra=None):
    """The environment of a LAMMPS run: Open MPI allowed as root (the CI runs as root) and
    without its single-copy mechanism (not permitted in containers), one OpenMP thread (the
    decks are pure MPI); `extra` on top."""
    env = dict(os.environ)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    env["OMP_NUM_THREADS"] = "1"
    env.update(extra or {})
    return env


def command(deck, variables=None, nprocs=1, lmp=None, plugin=None, log="none", screen=None,
            mpirun=None, always_mpirun=False, prefix=None):
    """The argument list that runs `deck` with `variables` (dict; values made str)."""
    variables = dict(variables or {})
    plugin = plugin if plugin is not None else default_plugin()
    cmd = [lmp or default_lmp(), "-in", str(deck), "-log", str(log)]
    if screen is not None:
        cmd += ["-screen", str(screen)]
    if "dmp_root" not in variables:
        cmd += ["-var", "dmp_root", ROOT]
    if plugin is not None and "dmp_plugin" not in variables:
        cmd += ["-var", "dmp_plugin", str(plugin)]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    cmd = list(prefix or []) + cmd
    if nprocs > 1 or always_mpirun:
        launcher = mpirun or os.environ.get("DMPVALVE_MPIRUN", "mpirun --oversubscribe")
        launcher = shlex.split(launcher) if isinstance(launcher, str) else list(launcher)
        cmd = launcher + ["-np", str(nprocs)] + cmd
    return cmd


def run(deck, variables=None, *, cwd=ROOT, check=True, timeout=None, env=None, **how):
    """Runs LAMMPS and waits (`how`: the keywords of command(): nprocs, lmp, plugin, log,
    screen, mpirun, always_mpirun, prefix); returns the CompletedProcess (stdout and stderr
    as text). check: raise LmpError when it fails."""
    cmd = command(deck, variables, **how)
    res = subprocess.run(cmd, cwd=cwd, env=mpi_env(env), capture_output=True, text=True,
                         timeout=timeout)
    if check and res.returncode != 0:
        raise LmpError(failure(cmd, res.returncode, res.stdout, res.stderr))
    return res


def start(deck, variables=None, *, cwd=ROOT, env=None, stdout=subprocess.DEVNULL,
          stderr=subprocess.PIPE, **how):
    """Starts LAMMPS in the background (`how` as for run()); returns the Popen."""
    return launch(command(deck, variables, **how), cwd=cwd, env=env, stdout=stdout,
                  stderr=stderr)


def launch(cmd, *, cwd=ROOT, env=None, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE):
    """Starts a command made by command() in the background, in mpi_env(env)."""
    return subprocess.Popen(cmd, cwd=cwd, env=mpi_env(env), stdout=stdout, stderr=stderr,
                            text=True)


def failure(cmd, rc, stdout="", stderr="", log=None):
    """The message of a failed run: command, exit code, output tails, the log's tail."""
    tail = log_tail(log) if log else ""
    return (f"{' '.join(map(str, cmd))} failed (rc {rc}):\n{(stdout or '')[-3000:]}\n"
            f"{(stderr or '')[-2000:]}" + (f"\nlog tail:\n{tail}" if tail else ""))


def log_tail(path, lines=25):
    """The last lines of a log file ('' when it is missing)."""
    if not path or not os.path.isfile(path):
        return ""
    with open(path, errors="replace") as fh:
        return "".join(fh.readlines()[-lines:])


def error_lines(text, most=3):
    """The lines of LAMMPS's output that say ERROR (the first `most`)."""
    return [ln.strip() for ln in text.splitlines() if "ERROR" in ln][:most]


# ---------------------------------------------------------------------------------------
# What the output says
# ---------------------------------------------------------------------------------------

def summary(text, tag):
    """The last summary line 'TAG key=value ...' of a deck's output as a dict (numbers as
    floats, the rest as strings); None when there is none."""
    lines = [ln for ln in text.splitlines() if ln.startswith(tag + " ")]
    if not lines:
        return None
    return {key: number_or_text(val) for key, val in re.findall(r"(\w[\w.]*)=(\S+)", lines[-1])}


def number_or_text(text):
    """A value a deck printed: a float where it is a number, else the text."""
    try:
        return float(text)
    except ValueError:
        return text


def parse_log(text):
    """Every run of a LAMMPS output: a dict per `run`, with loop (s), procs, steps, atoms,
    the last thermo row's columns (but Step, Time, Atoms), and from the MPI task timing
    breakdown per section S (pair, bond, neigh, comm, output, modify, other, ...):
    t_S (average time), min_S, max_S and pct_S (% of the loop); neigh_builds,
    neighs_per_atom, cpu_pct where LAMMPS prints them."""
    runs, cur, header, thermo = [], None, None, {}
    for line in text.splitlines():
        m = LOOP_RE.search(line)
        if m:
            cur = dict(loop=float(m.group(1)), procs=int(m.group(2)), steps=int(m.group(3)),
                       atoms=int(m.group(4)))
            # the run's last thermo line, e.g. v_vyrel of the throughput deck
            cur.update({k: v for k, v in thermo.items() if k not in ("Step", "Time", "Atoms")})
            runs.append(cur)
            header, thermo = None, {}
            continue
        words = line.split()
        if words and words[0] == "Step":
            header = words
            continue
        if header and len(words) == len(header):
            try:
                thermo = dict(zip(header, map(float, words)))
            except ValueError:
                pass
        if cur is None:
            continue
        parts = [p.strip() for p in line.split("|")]
        if len(parts) == 6 and re.fullmatch(r"[A-Z][a-z]+", parts[0]):
            # min, avg, max, %varavg, %total; "Other" has only avg and %total
            sec = parts[0].lower()
            for key, text in zip(("min", "t", "max", None, "pct"), parts[1:]):
                try:
                    if key:
                        cur[f"{key}_{sec}"] = float(text)
                except ValueError:
                    pass
        elif line.startswith("Neighbor list builds"):
            cur["neigh_builds"] = int(line.split("=")[1])
        elif line.startswith("Ave neighs/atom"):
            cur["neighs_per_atom"] = float(line.split("=")[1])
        elif "CPU use with" in line:
            m2 = re.search(r"([0-9.]+)% CPU use", line)
            if m2:
                cur["cpu_pct"] = float(m2.group(1))
    return runs


def read_log(path):
    """parse_log() of a log file."""
    with open(path, errors="replace") as fh:
        return parse_log(fh.read())


def deck_defaults(deck):
    """The defaults a deck declares for its -var options: {NAME: VALUE} of its top-level
    `variable NAME index VALUE` lines (what it runs with when not told otherwise)."""
    out = {}
    with open(deck) as fh:
        for line in fh:
            m = re.match(r"variable\s+(\w+)\s+index\s+(\S+)", line)
            if m:
                out.setdefault(m.group(1), m.group(2))
    return out
