"""Pictures of atlas files and simulations. Plot functions take a matplotlib Axes and compute no physics.

``maps`` (regime and continuous maps of atlas Datasets), ``figures`` (the paper's
Figs. 4-13), ``nonlinear`` (Figs. 14-17, from the simulate layer), ``gallery`` (every
figure into one folder with an index page), ``commands`` (the ``plot``, ``figure`` and
``atlas`` commands). Figures are ``matplotlib.figure.Figure`` objects on their own Agg
canvas (:func:`maps.new_figure`): no pyplot, and the process's backend is never changed.
"""
