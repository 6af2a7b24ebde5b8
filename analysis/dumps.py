"""The one reader of LAMMPS text dumps (`dump custom`, `write_dump custom`).

    frames = read_frames(path)          # [Frame(step, bounds, atoms)], every frame
    atoms = read_dump(path)             # the first frame's columns
    for header, atoms in iter_frames(path): ...     # one frame at a time, with its header

`atoms` maps each column of `ITEM: ATOMS` to a float64 array, in the file's atom order;
`bounds` is the (3, 2) array of the box bounds (lo, hi per dimension). A header also holds
the frame's box flags (`pp` periodic), atom count, columns and the optional `ITEM: TIME` and
`ITEM: UNITS` values (`dump_modify time yes / units yes`).
"""
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from analysis.cli import UserError


class DumpError(UserError, ValueError):
    """A dump that is not a whole LAMMPS text dump (cut short, another file's text): the
    message names the file and the frame; the tools stop on it with that one line."""


@dataclass
class Header:
    """One frame's header: timestep, optional time, atoms, box flags and bounds, columns."""
    step: int
    natoms: int
    flags: tuple
    lo: np.ndarray
    hi: np.ndarray
    columns: list
    time: float = None
    units: str = None
    triclinic: bool = False

    @property
    def periodic(self):
        return tuple(f == "pp" for f in self.flags)

    @property
    def bounds(self):
        return np.column_stack([self.lo, self.hi])


class Frame(NamedTuple):
    """One frame: its timestep, box bounds (3 x 2) and columns (name -> array)."""
    step: int
    bounds: np.ndarray
    atoms: dict


def read_header(fh):
    """Reads the ITEM lines of the next frame up to and including 'ITEM: ATOMS'.
    Returns a Header, or None at the end of the file."""
    vals = {}
    while True:
        line = fh.readline()
        if not line:
            if vals:
                raise ValueError("dump ends inside a frame header")
            return None
        if not line.startswith("ITEM:"):
            if not line.strip():
                continue
            raise ValueError(f"unexpected line in a dump header: {line.strip()[:80]!r}")
        item = line[5:].strip()
        if item.startswith("TIMESTEP"):
            vals["step"] = int(fh.readline().split()[0])
        elif item.startswith("TIME"):
            vals["time"] = float(fh.readline().split()[0])
        elif item.startswith("UNITS"):
            vals["units"] = fh.readline().strip()
        elif item.startswith("NUMBER OF ATOMS"):
            vals["natoms"] = int(fh.readline().split()[0])
        elif item.startswith("BOX BOUNDS"):
            words = item.split()[2:]
            tri = len(words) >= 3 and words[0] == "xy"
            flags = tuple(words[3:6] if tri else words[:3]) or ("pp", "pp", "pp")
            b = np.array([[float(v) for v in fh.readline().split()] for _ in range(3)])
            vals.update(flags=flags, lo=b[:, 0].copy(), hi=b[:, 1].copy(), triclinic=tri)
        elif item.startswith("ATOMS"):
            missing = {"step", "natoms", "lo"} - set(vals)
            if missing:
                raise ValueError(f"frame header lacks {sorted(missing)}")
            return Header(columns=item.split()[1:], **vals)
        else:                                   # an unknown item: one value line
            fh.readline()


def _atom_lines(fh, n):
    lines = [fh.readline() for _ in range(n)]
    if n and not lines[-1]:
        raise ValueError("dump ends inside a frame's atom lines")
    return lines


def _broken(path, headers, exc):
    """The DumpError of a dump that breaks after the frames `headers`."""
    where = (f"after {len(headers)} whole frames (the last of step {headers[-1].step})"
             if headers else "in its first frame")
    return DumpError(f"{path}: {exc}, {where}: a run stopped while writing it, or the file "
                     f"is not a LAMMPS text dump")


def scan_headers(path):
    """Headers of every frame (the atom lines skipped)."""
    headers = []
    with open(path) as fh:
        while True:
            try:
                h = read_header(fh)
                if h is None:
                    break
                _atom_lines(fh, h.natoms)
            except ValueError as exc:
                raise _broken(path, headers, exc) from None
            headers.append(h)
    if not headers:
        raise DumpError(f"{path}: no frame ('ITEM: ATOMS') found; is it a LAMMPS text dump?")
    return headers


def iter_frames(path):
    """(Header, columns) of each frame in turn; columns: name -> float64 array."""
    seen = []
    with open(path) as fh:
        while True:
            try:
                h = read_header(fh)
                if h is None:
                    return
                text = "".join(_atom_lines(fh, h.natoms))
                data = np.array(text.split(), dtype=float).reshape(h.natoms, len(h.columns))
            except ValueError as exc:
                raise _broken(path, seen, exc) from None
            seen.append(h)
            yield h, {c: data[:, k] for k, c in enumerate(h.columns)}


def read_frames(path):
    """Every frame of a dump: [Frame(step, bounds, atoms)]."""
    return [Frame(h.step, h.bounds, atoms) for h, atoms in iter_frames(path)]


def read_dump(path):
    """The first frame's columns (name -> array)."""
    for _, atoms in iter_frames(path):
        return atoms
    raise DumpError(f"{path}: no 'ITEM: ATOMS' section; is it a LAMMPS dump?")
