"""The pipeline's stages, one module each, in the order they run (``pipeline.STAGES``).

Each module holds the stage's pure functions (arrays and Skeletons in, new ones out)
and its ``run(state)``, which reads the :class:`~extraction.state.State` fields
earlier stages set and its own parameters (``state.params.<section>``) and sets the
fields it produces. docs/extraction.md, "The stages", lists them.
"""
