"""Searches at scale: the runner (serial, process pool, Dask), checkpoints and
the directory lock, and the fuzz campaign that shrinks, triages and writes findings."""

__all__: list[str] = []
