"""The command modules of the CLI layer: each has a ``register(app)`` that
:mod:`sprag_atlas.cli` calls (``plot``, ``figure``, ``atlas``: :mod:`.plot`;
``simulate``: :mod:`.simulate`; ``design``: :mod:`.design`; ``export`` and the
verdict ``info`` prints: :mod:`.verdict`; ``boundaries``, ``critical``: :mod:`.trace`)."""
