"""The world model of the paper, bottom to top: nothing here simulates.

:mod:`.params` (Sec. II-IV parameters, Sec. VI defaults, the hypotheses of the propositions)
-> :mod:`.geometry` (range, bearing eq. 3, barrier weights eqs. 7-10, the rates of eq. 1)
-> :mod:`.law` (the control law eqs. 4-15 and the 2D baseline of [12]), :mod:`.batched_law`
(the ``@batched`` form of a law), :mod:`.mutants` (planted faults of the law)
-> :mod:`.noise`, :mod:`.disturbance` and :mod:`.world` (the world's knobs and adversarial
signals beyond the paper's ideal) -> :mod:`.scenarios` (initial states and the Sec. VI
scenarios) -> :mod:`.loading` (controllers by name and their JSON specs).
The engines that run the model are in :mod:`fovca_verify.engines`.
"""

__all__: list[str] = []
