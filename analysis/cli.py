"""Pieces shared by the command lines: argparse types (analysis.sweep, analysis.valve_job),
the CSV file of a list of result rows (the analysis tools and the benchmarks), and the way a
tool stops on a user's mistake (UserError: one line, exit status 2; run_main)."""
import argparse
import csv
import sys


def pair_option(flag, form):
    """An argparse type for `flag FORM` options of the form NAME=VALUE (form names its two
    parts in the error, e.g. "NAME=FOLDER") -> (NAME, VALUE)."""
    def parse(text):
        key, sep, value = text.partition("=")
        if not sep or not key or not value:
            raise argparse.ArgumentTypeError(f"{flag} takes {form}, got {text!r}")
        return key, value
    return parse


# --var NAME=VALUE (an lmp -var of the deck)
var_option = pair_option("--var", "NAME=VALUE")


def positive(text):
    """A number > 0."""
    v = float(text)
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


def write_rows(path, rows):
    """rows (a list of dicts with the same keys, in the order of the first) as a CSV file
    with a header line."""
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


class UserError(Exception):
    """A mistake in a tool's input (a missing, empty or mismatched file, a folder of another
    kind, a time outside the run): the tool stops with this one line and exit status 2. Any
    other exception is a bug and keeps its traceback."""


# a path the user gave that is not there or not of its kind
_USER_OS_ERRORS = (FileNotFoundError, IsADirectoryError, NotADirectoryError)


def run_main(main, prog, argv=None):
    """main(argv); a UserError (or a missing input file) becomes 'ERROR: prog: message' on
    stderr and exit status 2. The tools' entry: sys.exit(run_main(main, "analysis.X"))."""
    try:
        return main(argv)
    except UserError as exc:
        print(f"ERROR: {prog}: {exc}", file=sys.stderr)
    except _USER_OS_ERRORS as exc:
        print(f"ERROR: {prog}: {exc.filename}: {exc.strerror}", file=sys.stderr)
    return 2
