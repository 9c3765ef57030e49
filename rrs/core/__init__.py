"""The RRS maths: junction, Hermite approach, orientation, timing (TOPP-RA), IK, candidate rules.

The ground floor of the toolkit: it imports numpy and scipy, and toppra, pinocchio or
lerobot only in the modules that need them. Everything above it (``dataset_tools``, the
annotators, validators and trainer, ``rrs.augment``, ``rrs.cli``) may import it; it imports
none of them. The public names are re-exported by :mod:`rrs` (``rrs.select_junction``, ...).
"""
