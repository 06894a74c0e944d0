"""The load sequence of Verotti et al. 2016 §11.2: 0.2 N along x, y, z, then 0.5 N m about x, y, z, each ramped
smoothly."""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np


def _smooth_step(s: np.ndarray) -> np.ndarray:
    """``10s³ − 15s⁴ + 6s⁵``: 0 → 1 with zero first and second derivatives at both ends."""
    return np.asarray(s**3 * (10.0 + s * (-15.0 + 6.0 * s)))


@dataclass(frozen=True)
class Load:
    """One load of a sequence: ``wrench = [f; m]`` (base axes), raised from ``start`` over ``ramp`` seconds by
    a C² quintic ``10s³ − 15s⁴ + 6s⁵`` (gentle: it excites the lightly damped modes little), held for ``hold``
    seconds, lowered over ``ramp`` seconds."""

    label: str
    wrench: Tuple[float, float, float, float, float, float]
    start: float
    ramp: float
    hold: float

    @property
    def is_force(self) -> bool:
        """Whether the load is a force (else a pure couple)."""
        return bool(np.linalg.norm(self.wrench[:3]) > 0.0)

    @property
    def hold_window(self) -> Tuple[float, float]:
        """The settled part of the hold (its second half), where the static response is read."""
        end = self.start + self.ramp + self.hold
        return end - 0.5 * self.hold, end

    @property
    def end(self) -> float:
        """The time the load is back to zero."""
        return self.start + 2.0 * self.ramp + self.hold

    def scale(self, t: np.ndarray) -> np.ndarray:
        """The load factor in ``[0, 1]`` at times ``t``.

        >>> Load("Fx", (1.0, 0, 0, 0, 0, 0), 0.0, 1.0, 1.0).scale(np.array([0.5, 1.5, 2.5])).tolist()
        [0.5, 1.0, 0.5]
        """
        t = np.asarray(t, dtype=float)
        up = np.clip((t - self.start) / self.ramp, 0.0, 1.0)
        down = np.clip((t - self.start - self.ramp - self.hold) / self.ramp, 0.0, 1.0)
        return np.asarray(_smooth_step(up) - _smooth_step(down))


@dataclass(frozen=True)
class LoadSequence:
    """Loads applied one after the other; ``duration`` is the simulated time."""

    loads: Tuple[Load, ...]
    duration: float

    def wrench(self, t: float) -> np.ndarray:
        """The total wrench ``[f; m]`` at time ``t``."""
        return np.asarray(self.wrench_series(np.array([t]))[0])

    def wrench_series(self, t: np.ndarray) -> np.ndarray:
        """The total wrench at each of the times ``t`` (T,), shape (T, 6)."""
        t = np.asarray(t, dtype=float)
        w = np.zeros((t.size, 6))
        for load in self.loads:
            w += np.outer(load.scale(t), np.asarray(load.wrench, dtype=float))
        return w


def paper_load_sequence(
    force: float = 0.2,
    moment: float = 0.5,
    ramp: float = 0.6,
    hold: float = 1.6,
    pause: float = 0.4,
) -> LoadSequence:
    """Verotti et al. 2016 §11.2: ``force`` N along x, y, z, then ``moment`` N m about x, y, z, each ramped, held, lowered.

    >>> seq = paper_load_sequence()
    >>> [l.label for l in seq.loads]
    ['Fx', 'Fy', 'Fz', 'Mx', 'My', 'Mz']
    >>> seq.wrench(seq.loads[0].start + seq.loads[0].ramp + 0.1)[:3].round(12).tolist()
    [0.2, 0.0, 0.0]
    """
    loads: List[Load] = []
    t = pause
    for kind, magnitude in (("F", force), ("M", moment)):
        for axis, name in enumerate("xyz"):
            w = [0.0] * 6
            w[axis + (0 if kind == "F" else 3)] = magnitude
            loads.append(Load(f"{kind}{name}", tuple(w), t, ramp, hold))  # type: ignore[arg-type]
            t += 2.0 * ramp + hold + pause
    return LoadSequence(tuple(loads), t)
