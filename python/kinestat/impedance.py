"""Spatial impedance control (Fasse & Broenink 1997, seed 001). Owned by the impedance engineer.

This stub exists so the package layout is complete; the real module replaces it.
"""

from __future__ import annotations

import sys
from typing import List


def main(argv: List[str]) -> int:
    """Entry point of ``kinestat impedance``: not available yet.

    >>> main([])
    2
    """
    print("kinestat impedance: not available yet", file=sys.stderr)
    return 2
