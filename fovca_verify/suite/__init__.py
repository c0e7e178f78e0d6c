"""The pytest verification suite: every property, against your controller, with hypothesis.

Run it as ``pytest --pyargs fovca_verify.suite --fovca-controller package.module:name``
(default: the paper's law). Each property is a hypothesis test over the ``pair`` space; a
failure is shrunk, written as a counterexample file, and reported with its replay command.
Options: ``--fovca-examples N`` (hypothesis examples per property), ``--fovca-steps N``
(steps per simulation), ``--fovca-out DIR`` (where counterexample files go).
"""
