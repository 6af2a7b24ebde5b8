"""A finished valve run's rows and frames cover it once each, in order, without gaps.

    problems = run_check.check(out, nsteps, dt, variables)     # [] when whole

inputs/valve.in writes a row of valve_thermo.txt every nthermo = ceil(nsteps / nrows) steps
from step 0, and a frame of valve.dump and valve_sph.dump every nevery = ceil(nsteps /
nframes) steps from step 0, plus the last step when nevery does not divide it. A run made
of pieces (analysis.valve_job) or one that was killed and started again (analysis.sweep)
must give exactly these: check() says, one line per file, where one does not (the first
gap, repeat, torn frame or missing end). analysis.valve_job runs it before it reports a
finished run, analysis.sweep before it writes a run's done.json.
"""
import math
import mmap
import os

from dmpvalve.lmp import deck_defaults

SERIES = "valve_thermo.txt"
DUMPS = ("valve.dump", "valve_sph.dump")
FRAME = b"ITEM: TIMESTEP\n"
HEADER_LINES = 9          # TIMESTEP, step, NUMBER OF ATOMS, n, BOX BOUNDS + 3, ATOMS


def intervals(nsteps, variables, deck):
    """(nthermo, nevery) of a run of nsteps steps with these -var options (the deck's
    defaults for nrows and nframes where they are not given), as the deck computes them."""
    defaults = deck_defaults(deck)
    nrows = int(variables.get("nrows", defaults["nrows"]))
    nframes = int(variables.get("nframes", defaults["nframes"]))
    return math.ceil(nsteps / nrows), math.ceil(nsteps / nframes)


def check_rows(path, nsteps, nthermo, dt):
    """None when the rows of valve_thermo.txt are at steps 0, nthermo, ... up to nsteps,
    once each (the times printed to 6 digits); else what is wrong, first problem only."""
    if not os.path.isfile(path):
        return f"{path} is missing"
    want = nsteps // nthermo + 1
    k = 0
    with open(path, errors="replace") as fh:
        for lineno, line in enumerate(fh, 1):
            if line.startswith("#"):
                continue
            words = line.split()
            try:
                t = float(words[0])
                if len(words) < 2 or not line.endswith("\n"):
                    raise ValueError
            except (ValueError, IndexError):
                return f"{path} line {lineno} is not a whole row: {line.strip()[:60]!r}"
            expect = k * nthermo * dt
            tol = 1e-5 * abs(expect) + 1e-9 * nthermo * dt
            if k >= want:
                return (f"{path} line {lineno}: a row at t = {t:g} s past the run's last "
                        f"row (t = {(want - 1) * nthermo * dt:g} s, step {nsteps})")
            if t > expect + tol:
                return (f"{path} line {lineno}: the rows jump to t = {t:g} s; the rows from "
                        f"t = {expect:g} s (step {k * nthermo}) are missing")
            if t < expect - tol:
                return (f"{path} line {lineno}: a row at t = {t:g} s again (or out of "
                        f"order) after the row of t = {(k - 1) * nthermo * dt:g} s")
            k += 1
    if k < want:
        return (f"{path} ends at its row {k} (t = {(k - 1) * nthermo * dt:g} s); the rows "
                f"up to t = {(want - 1) * nthermo * dt:g} s (step {nsteps}) are missing")
    return None


def frames(path):
    """[(step, byte offset, atoms, lines, ends with a newline)] of a LAMMPS text dump,
    found with mmap (a long run's dump holds millions of lines)."""
    size = os.path.getsize(path)
    if size == 0:
        return []
    out = []
    with open(path, "rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
        starts = []
        i = mm.find(FRAME)
        while i != -1:
            starts.append(i)
            i = mm.find(FRAME, i + 1)
        if not starts or starts[0] != 0:
            starts.insert(0, 0)
        for a, b in zip(starts, starts[1:] + [size]):
            block = mm[a:b]
            head = block[:4096].split(b"\n", 4)
            try:
                if not block.startswith(FRAME):
                    raise ValueError
                step, natoms = int(head[1]), int(head[3])
            except (ValueError, IndexError):
                step, natoms = None, None
            out.append((step, a, natoms, block.count(b"\n"), block.endswith(b"\n")))
    return out


def check_frames(path, nsteps, nevery):
    """None when the dump holds frames at steps 0, nevery, ... and nsteps, once each and
    whole; else what is wrong, first problem only."""
    if not os.path.isfile(path):
        return f"{path} is missing"
    want = list(range(0, nsteps + 1, nevery))
    if want[-1] != nsteps:
        want.append(nsteps)
    got = frames(path)
    for k, (step, offset, natoms, lines, whole) in enumerate(got):
        if step is None:
            return f"{path} byte {offset}: not a frame (no 'ITEM: TIMESTEP', step and count)"
        if not whole or lines != HEADER_LINES + natoms:
            return (f"{path}: the frame of step {step} is torn ({lines} lines, a frame of "
                    f"{natoms} atoms has {HEADER_LINES + natoms})")
        if k >= len(want):
            return f"{path}: a frame of step {step} past the run's last, step {nsteps}"
        if step > want[k]:
            return (f"{path}: the frames jump from step {want[k - 1] if k else '-'} to "
                    f"{step}; the frame of step {want[k]} is missing")
        if step < want[k]:
            return f"{path}: the frame of step {step} again (or out of order) at byte {offset}"
    if len(got) < len(want):
        last = got[-1][0] if got else "-"
        return (f"{path} ends at the frame of step {last}; the frames up to step {nsteps} "
                "are missing")
    return None


def check(out, nsteps, dt, variables, deck):
    """Every problem of a finished run's rows and frames in folder out (one line per file),
    [] when they cover the run of nsteps steps of dt once each."""
    nthermo, nevery = intervals(nsteps, variables, deck)
    problems = [check_rows(os.path.join(out, SERIES), nsteps, nthermo, dt)]
    problems += [check_frames(os.path.join(out, d), nsteps, nevery) for d in DUMPS]
    return [p for p in problems if p]
