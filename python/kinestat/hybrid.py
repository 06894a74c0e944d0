"""The 3-RPR compliant wrist and hybrid force/position control (seed 002). Owned by the hybrid engineer.

This stub exists so the package layout is complete; the real module replaces it.
"""

from __future__ import annotations

import sys
from typing import List


def main(argv: List[str]) -> int:
    """Entry point of ``kinestat hybrid``: not available yet.

    >>> main([])
    2
    """
    print("kinestat hybrid: not available yet", file=sys.stderr)
    return 2
