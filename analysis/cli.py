"""Pieces shared by the command lines: argparse types (analysis.sweep, analysis.valve_job)
and the CSV file of a list of result rows (the analysis tools and the benchmarks)."""
import argparse
import csv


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
