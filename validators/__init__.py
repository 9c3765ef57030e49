"""Validators: typed checks of trajectories, labels, datasets and physics replay."""
