"""Studies built on the layers below: the paper's claims, Figs. 3/4/6, envelope maps,
the mutant self-test, the benchmarks and ``fovca verify``."""

__all__: list[str] = []
