"""Example controllers (from the repository root: ``--controller examples.NAME:controller``)."""
