"""Where the guarantee ends beyond the paper's ideal world (``fovca reproduce robustness``).

:mod:`.boundary` (a bisection on one knob, each probe a falsifier run) -> :mod:`.study` (one
verdict per knob and property) -> :mod:`.render` (the table and one plot per row).
"""

__all__: list[str] = []
