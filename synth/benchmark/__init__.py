"""The DAF tractor-semitrailer active-suspension benchmark: the application built on the toolkit.

Parameters, models, roads, comfort, limits, the generalized plant, evaluation, limit of performance,
tuner, configuration, pipeline and report. Depends on the toolkit (``synth.lti``, ``synth.synthesis``,
``synth.realize``, ``synth.study``), never the other way round.
"""
