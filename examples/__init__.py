"""Example controllers for fovca-verify (run from the repository root: ``examples.NAME:controller``)."""
