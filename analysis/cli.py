"""argparse types shared by the command lines (analysis.sweep, analysis.valve_job)."""
import argparse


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
