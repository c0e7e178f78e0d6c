"""The engines that run the model, bottom to top; each gives the same numbers as the reference.

:mod:`.adapter` (the one checked call of a controller, shared by every engine)
-> :mod:`.kernel` (the compiled batched kernel for the built-in laws), :mod:`.compiled` (a
user's ``@numba.njit`` law inside that kernel), :mod:`.batched` (``B`` encounters per call of
a ``@batched`` numpy law) -> :mod:`.perception` (the reference's world step)
-> :mod:`.reference` (the readable engine: any controller, the full trace; and the dispatch of
a batch to the fastest engine that can run it) -> :mod:`.properties` (the margins of a run)
-> :mod:`.lean` (the margins of one run of any controller, without a trace).
"""

__all__: list[str] = []
