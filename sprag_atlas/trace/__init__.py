"""Boundaries and critical values to a tolerance, from the models' exact labels.

:mod:`.tracer` traces every boundary of a 2-D slice (and level sets of continuous
outputs) into ordered polylines with codimension-2 points; :mod:`.critical` finds the
crossings along one axis and their folds; :mod:`.bisect` the crossing search both use;
:mod:`.probe` what they evaluate; :mod:`.run` scenes to runs through the engine's
executor; :mod:`.store` the CF files (the CLI glue: :mod:`sprag_atlas.commands.trace`).
"""
