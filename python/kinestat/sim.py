"""Closed-loop simulations (MuJoCo) of the arms and controllers. Owned by the simulation engineer.

This stub exists so the package layout is complete; the real module replaces it.
"""

from __future__ import annotations

import sys
from typing import List


def main(argv: List[str]) -> int:
    """Entry point of ``kinestat simulate``: not available yet.

    >>> main([])
    2
    """
    print("kinestat simulate: not available yet", file=sys.stderr)
    return 2
