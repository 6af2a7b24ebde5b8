"""Pieces shared by the command lines: argparse types (analysis.sweep, analysis.valve_job)
and the CSV file of a list of result rows (the analysis tools and the benchmarks)."""
import argparse
import csv


def var_option(text):
    """--var NAME=VALUE (an lmp -var of the deck) -> (NAME, VALUE)."""
    key, sep, value = text.partition("=")
    if not sep or not key or not value:
        raise argparse.ArgumentTypeError(f"--var takes NAME=VALUE, got {text!r}")
    return key, value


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
