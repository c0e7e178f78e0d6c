"""``fovca risk``: the probability of an event per encounter, in the order it is computed.

:mod:`.events` (the event and its limit state) -> :mod:`.estimators` (crude Monte Carlo and
OpenTURNS' rare-event estimators) -> :mod:`.curve` (the risk curve and its extrapolation),
:mod:`.sobol` (Sobol' indices) -> :mod:`.resume` (the crude study's checkpoint)
-> :mod:`.study` (one study, its files) -> :mod:`.verify` (the risk section of ``fovca verify``).
"""

__all__: list[str] = []
