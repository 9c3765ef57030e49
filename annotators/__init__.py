"""Annotators: EE pose, subtasks, hand state, masks, progress, plans and action chunks."""
