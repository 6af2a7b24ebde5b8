"""The -var check of a deck (called by check_vars.in, in LAMMPS's embedded Python).

LAMMPS keeps a -var that the deck never reads without a word, so a typo (-var tme 5) or a
variable of another deck runs the default model. This check compares the -var names of the
command line (/proc/self/cmdline, the same on every MPI rank; without an -in, the variables
that exist when it runs and that the deck does not define itself) with the names the deck
declares: its `variable NAME index` lines are the names a user may set, read from the -in
file, from the deck the caller names, and from every file they include that can be found
now (`include ${dmp_root}/...`, the scene's `${geom}/valve.params.in`), so a variable added
to a deck is known without a list to keep. A name the deck defines in another style (equal,
string, ...) is refused too.
It then checks the values the deck lists in `variable dmp_var_checks string "..."`, items
separated by blanks:

    NAME=yes|no          one of these words, exactly
    NAME=(0,inf)         a number in this interval ( ) open, [ ] closed
    NAME=int[1,inf)      a whole number in it
    NAME=auto|int[1,inf) a word or a number

Every rank runs the check (same answer). It answers "ok", or "failed" with the message in
the string variable dmp_vars_msg, which check_vars.in prints (rank 0, screen and log) before
it quits on every rank.
"""
import ctypes
import difflib
import math
import os
import re

DMPVARS_DEF = re.compile(r"\bvariable\s+(\w+)\s+(\w+)\s*(\S*)")
DMPVARS_INCLUDE = re.compile(r"\binclude\s+\"?([^\s\"']+)")
DMPVARS_SUBST = re.compile(r"\$\{(\w+)\}|\$(\w)")
DMPVARS_RANGE = re.compile(r"^(int)?([\[(])\s*([^,]+),\s*([^\])]+)([\])])$")
try:  # set while LAMMPS's python command runs this file (and removed after it)
    DMPVARS_HERE = os.path.dirname(os.path.abspath(__file__))
except NameError:
    DMPVARS_HERE = None
# the include files every checked deck reads: their variables are known whatever the paths
DMPVARS_OWN = ["check_vars.in", "dmpvalve.in"]


def dmpvars_lib(capsule):
    get = ctypes.pythonapi.PyCapsule_GetPointer
    get.restype = ctypes.c_void_p
    get.argtypes = [ctypes.py_object, ctypes.c_char_p]
    lib = ctypes.CDLL(None)  # the LAMMPS library already in this process
    for name, res, args in [
            ("lammps_id_count", ctypes.c_int, [ctypes.c_void_p, ctypes.c_char_p]),
            ("lammps_id_name", ctypes.c_int, [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                                              ctypes.c_char_p, ctypes.c_int]),
            ("lammps_extract_variable", ctypes.c_void_p,
             [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p]),
            ("lammps_set_variable", ctypes.c_int,
             [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p])]:
        fn = getattr(lib, name)
        fn.restype, fn.argtypes = res, args
    return lib, get(capsule, None)


def dmpvars_existing(lib, ptr):
    """The names of every LAMMPS variable defined now."""
    names, buf = [], ctypes.create_string_buffer(256)
    for k in range(lib.lammps_id_count(ptr, b"variable")):
        if lib.lammps_id_name(ptr, b"variable", k, buf, 256):
            names.append(buf.value.decode())
    return names


def dmpvars_value(lib, ptr, name):
    """The text of an index or string variable (only call it for those: an equal-style
    variable would come back as a number to free)."""
    p = lib.lammps_extract_variable(ptr, name.encode(), None)
    return ctypes.cast(p, ctypes.c_char_p).value.decode() if p else None


def dmpvars_cmdline():
    """(the -in file, the names of the -var given) of this process's command line (every
    MPI rank has the same); (None, None) without an -in (input from stdin, or LAMMPS driven
    from Python: the -var are then told from the variables that exist)."""
    try:
        with open("/proc/self/cmdline", "rb") as fh:
            argv = fh.read().decode(errors="replace").split("\0")
    except OSError:
        return None, None
    deck = next((argv[k + 1] for k, a in enumerate(argv[:-1]) if a in ("-in", "-i")), None)
    if deck is None:
        return None, None
    return deck, [argv[k + 1] for k, a in enumerate(argv[:-1]) if a in ("-var", "-v")]


def dmpvars_scan(path, resolve, seen, index, other):
    """Adds the `variable NAME index DEFAULT` lines of path (and of the files it includes
    that exist, their paths resolved by resolve()) to index (name: its first default), the
    other defined names to other (name: its style)."""
    if path is None or path in seen or not os.path.isfile(path):
        return
    seen.add(path)
    with open(path, errors="replace") as fh:
        text = fh.read()
    for line in re.sub(r"&[ \t]*\n", " ", text).splitlines():
        code = line.split("#")[0] if not line.lstrip().startswith("if") else line
        for name, style, default in DMPVARS_DEF.findall(code):
            if style == "index":
                index.setdefault(name, default)
            else:
                other.setdefault(name, style)
        for inc in DMPVARS_INCLUDE.findall(code):
            dmpvars_scan(resolve(inc), resolve, seen, index, other)


def dmpvars_known(decks, resolve):
    index, other, seen = {}, {}, set()
    for deck in decks:
        dmpvars_scan(deck, resolve, seen, index, other)
    return index, other


def dmpvars_nearest(name, known):
    """The known name closest to name, case aside (-var EPS: eps)."""
    lower = {k.lower(): k for k in sorted(known, reverse=True)}
    return lower[difflib.get_close_matches(name.lower(), sorted(lower), n=1, cutoff=0.0)[0]]


def dmpvars_words(items):
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def dmpvars_interval(text):
    """A range item -> (whole, lo, lo_open, hi, hi_open, words), or None for a word."""
    m = DMPVARS_RANGE.match(text)
    if not m:
        return None
    whole, lb, lo, hi, rb = m.groups()
    lo, hi = float(lo), float(hi)
    if whole and math.isinf(hi):
        words = f"a whole number {'>' if lb == '(' else '>='} {lo:g}"
    elif math.isinf(hi):
        words = f"a number {'>' if lb == '(' else '>='} {lo:g}"
    else:
        words = f"{'a whole number' if whole else 'a number'} in {lb}{lo:g}, {hi:g}{rb}"
    return bool(whole), lo, lb == "(", hi, rb == ")", words


def dmpvars_fits(value, rng):
    whole, lo, lo_open, hi, hi_open, _ = rng
    try:
        v = float(value)
    except ValueError:
        return False
    if not math.isfinite(v) or (whole and not v.is_integer()):
        return False
    return (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)


def dmpvars_bad_value(name, value, spec):
    """The message for value against spec ('yes|no', 'auto|int[1,inf)'), or None if it fits."""
    alts = spec.split("|")
    ranges = [r for r in map(dmpvars_interval, alts) if r]
    words = [a for a in alts if not DMPVARS_RANGE.match(a)]
    if value in words or any(dmpvars_fits(value, r) for r in ranges):
        return None
    return f"{name} = {value} must be {dmpvars_words(words + [r[-1] for r in ranges])}"


def dmpvars_name_errors(given, index, other, label):
    """The messages for the -var names that are not the deck's index variables."""
    errors = []
    for name in dict.fromkeys(given):
        if name in index:
            continue
        if name in other:
            errors.append(f"-var {name} is not a variable a run sets: {label} (or a file it "
                          f"reads) defines it as a{'n' if other[name][0] in 'aeiou' else ''} "
                          f"{other[name]}-style variable, which a -var cannot change")
        else:
            near = f" (the nearest it has: {dmpvars_nearest(name, index)})" if index else ""
            errors.append(f"-var {name} is not a variable of {label}{near}; LAMMPS would run "
                          f"without it")
    return errors


def dmpvars_retired_errors(given, retired):
    """The messages for the -var names a deck still defines but no longer reads
    (dmp_var_retired: 'NAME: what to give instead; NAME: ...'): a -var of one would change
    nothing without a word."""
    errors = []
    for item in retired.split(";"):
        name, _, instead = item.partition(":")
        if name.strip() in given:
            errors.append(f"-var {name.strip()} no longer sets anything: {instead.strip()}")
    return errors


def dmpvars_value_errors(checks, index, given, value):
    """The messages for the values outside the deck's checks (dmp_var_checks' items) of the
    index variables defined now (value(name) their text)."""
    errors, failed = [], set()
    for item in checks.split():
        name, _, spec = item.partition("=")
        # a default that is another variable (total: ${time}) fails with it: named once
        if value(name) is None or name not in index or \
                (name not in given and index[name].strip("${}") in failed):
            continue
        bad = dmpvars_bad_value(name, value(name), spec)
        if bad:
            failed.add(name)
            errors.append(bad)
    return errors


def dmp_check_vars(capsule, deck):
    lib, ptr = dmpvars_lib(capsule)
    existing = set(dmpvars_existing(lib, ptr))
    values = {}

    def value(name):
        """The text of an index or string variable defined now, else None."""
        if name not in values:
            values[name] = dmpvars_value(lib, ptr, name) if name in existing else None
        return values[name]

    own = [os.path.join(DMPVARS_HERE, f) for f in DMPVARS_OWN] if DMPVARS_HERE else []
    cmdline_deck, given = dmpvars_cmdline()
    decks = [cmdline_deck, deck] + own
    label = os.path.basename(decks[0] or deck)
    index, _ = dmpvars_known(decks, lambda p: None)  # first the names, then the paths

    def resolve(path):
        def sub(m):
            name = m.group(1) or m.group(2)
            if name not in index or value(name) is None:
                raise KeyError(name)
            return value(name)
        try:
            return DMPVARS_SUBST.sub(sub, path)
        except KeyError:
            return None  # a path this check cannot know yet

    index, other = dmpvars_known(decks, resolve)
    # the command line's -var; without an -in, the variables neither style of line defines
    given = given if given is not None else [n for n in existing if n not in other]
    errors = dmpvars_name_errors(given, index, other, label)
    errors += dmpvars_retired_errors(given, value("dmp_var_retired") or "")
    errors += dmpvars_value_errors(value("dmp_var_checks") or "", index, given, value)
    if not errors:
        return "ok"
    if len(errors) > 1:
        errors.append(f"{len(errors)} bad -var (the deck's header lists its variables and "
                      f"their values)")
    # check_vars.in prints it (rank 0: the screen and the log)
    text = "\n".join(f"ERROR: {label}: {msg}" for msg in errors)
    lib.lammps_set_variable(ptr, b"dmp_vars_msg", text.encode())
    return "failed"
