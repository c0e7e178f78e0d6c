"""Users' own requirements: STL specs (parsed by rtamt) and Python functions over a run's
signals, each a signed margin (negative: violated)."""

__all__: list[str] = []
