"""No committed text names one machine's folders: a reader's checkout, temporary folder and
home are elsewhere, so docs, messages and comments give paths relative to the checkout (or
placeholders such as DMP_ROOT, $PWD, DIR; ~/.cache/dmpvalve for the cache)."""
import os
import re
import subprocess

from dmpvalve.paths import ROOT

# folders of one machine: this checkout and its parent, the home folder, the usual roots
# of work and scratch folders (a path starts after a space, quote, bracket or `=`)
FOLDERS = sorted({ROOT, os.path.dirname(ROOT), os.path.expanduser("~"), "/tmp", "/work",
                  "/root", "/home"} - {"/", ""}, key=len, reverse=True)
ABSOLUTE = re.compile(r"(?:^|[\s`'\"(\[=:,])(" + "|".join(re.escape(f) for f in FOLDERS)
                      + r")(?=/|[\s`'\")\],.:;]|$)")
TEXT = (".md", ".py", ".in", ".sh", ".slurm", ".txt", ".toml", ".cpp", ".h", ".cfg",
        ".json", ".csv", ".yml", ".yaml")
NAMES = ("Makefile", "CMakeLists.txt", "run")
SELF = "tests/python/test_doc_paths.py"          # names the folders it looks for


def committed_files():
    """The checkout's committed text files (git ls-files; without git, every file but the
    build and results folders)."""
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split("\n")
    except (OSError, subprocess.CalledProcessError):
        out = [os.path.relpath(os.path.join(d, f), ROOT) for d, dirs, files in os.walk(ROOT)
               for f in files if not d.startswith(os.path.join(ROOT, "build"))
               and not d.startswith(os.path.join(ROOT, "results"))]
    return [f for f in out if f and (f.endswith(TEXT) or os.path.basename(f) in NAMES)
            and os.path.isfile(os.path.join(ROOT, f)) and f != SELF]


def machine_paths(text):
    """(line number, the folder named) for each absolute folder of this machine in text."""
    return [(n, m.group(1)) for n, line in enumerate(text.splitlines(), 1)
            for m in ABSOLUTE.finditer(line)]


def test_finder_sees_machine_folders():
    assert machine_paths(f"run it from {ROOT}/inputs") == [(1, ROOT)]
    assert [n for n, _ in machine_paths("x\n`cd /tmp/x && lmp`")] == [2]
    assert [n for n, _ in machine_paths("-var out=/home/someone/dmpvalve/results")] == [1]
    # the cache under ~, paths relative to the checkout, system programs: fine
    assert machine_paths("~/.cache/dmpvalve/lammps-peer results/valve /usr/bin/python3 "
                         "inputs/tmp/x $TMPDIR/x") == []


def test_no_machine_folders_in_committed_text():
    files = committed_files()
    assert len(files) > 50, "the checkout's files were not found"
    found = []
    for f in files:
        with open(os.path.join(ROOT, f), errors="replace") as fh:
            found += [f"{f}:{n}: {folder}" for n, folder in machine_paths(fh.read())]
    assert found == [], "absolute folders of one machine (use paths relative to the checkout):\n" \
        + "\n".join(found)
