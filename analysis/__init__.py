"""dmpvalve post-processing: analytic reference flows, validation metrics, plots."""
