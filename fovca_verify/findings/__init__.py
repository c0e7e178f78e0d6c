"""One finding: its counterexample file, its triage in three tiers, plots, the
fingerprint of what produced it, replay verdicts and the verify report."""

__all__: list[str] = []
