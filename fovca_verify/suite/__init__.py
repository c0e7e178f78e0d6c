"""The pytest verification suite: every property, against your controller, searched as
``fovca fuzz`` searches it.

Run it as ``pytest --pyargs fovca_verify.suite --fovca-controller package.module:name``
(default: the paper's law). Each property is one fuzz campaign (the same falsifier, space,
shrinking and triage); a failure names its counterexample file and its replay command, a pass
is "not refuted in N simulations". Options: ``--fovca-examples N`` (simulations per property)
or ``--fovca-time SECONDS`` (default: what a few minutes fit at the measured throughput,
:mod:`fovca_verify.suite.strength`), ``--fovca-steps N`` (steps per simulation),
``--fovca-out DIR`` (where the campaigns' files go), ``--fovca-spec FORMULA``,
``--fovca-spec-file FILE`` or ``--fovca-requirement MOD:NAME`` (a requirement of your own,
one more campaign, as ``fovca fuzz --spec``). The terminal summary states each property's
simulations, method and best margin.
"""

__all__: list[str] = []
