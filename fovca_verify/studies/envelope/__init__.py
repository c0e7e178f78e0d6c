"""``fovca envelope``: the worst margin a falsifier finds over a grid of parameters.

:mod:`.axes` (an axis ``NAME=LO:HI``) -> :mod:`.study` (the cells, their searches and their
journal) -> :mod:`.render` (heatmap, CSV, report, JSON) -> :mod:`.maps` (the paper's own
limits as the maps of ``fovca reproduce envelope``).
"""

__all__: list[str] = []
