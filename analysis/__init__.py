"""dmpvalve post-processing: analytic reference flows, validation metrics and the functions
decks call (deck_hooks), the valve's figures and agglomerates, the eps sweep and its report,
the cluster job."""
