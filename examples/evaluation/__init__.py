"""Closed-loop generalisation splits of the embedded MuJoCo scene and their evaluation.

- :mod:`examples.evaluation.splits`: the episode specifications in ``examples/splits/*.json``.
- :mod:`examples.evaluation.recipes`, :mod:`examples.evaluation.builder`: how they are drawn.
- :mod:`examples.evaluation.env`: the scene as a :class:`rain_model.runner.RainEnv`.
- :mod:`examples.evaluation.closed_loop`: rollouts with the subtask runner, success per split.
- :mod:`examples.evaluation.open_loop`: plan and chunk errors on demonstrated episodes.
- :mod:`examples.evaluation.table`: the ablation table (Markdown + JSON) and bar chart.
"""
