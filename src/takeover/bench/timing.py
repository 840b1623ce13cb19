"""Timing helpers for benchmarks: per-call samples and their summary."""

from __future__ import annotations

import time

import numpy as np

__all__ = ["summarize_ns", "Stopwatch"]


def summarize_ns(samples_ns: np.ndarray) -> dict[str, float]:
    """Median, p99 and max of per-call times, in microseconds."""
    us = np.asarray(samples_ns, dtype=float) / 1e3
    return {"median_us": float(np.median(us)), "p99_us": float(np.percentile(us, 99)),
            "max_us": float(us.max()), "n": int(us.size)}


class Stopwatch:
    """Collects per-call durations in a preallocated array."""

    def __init__(self, n: int):
        self.samples = np.zeros(n, dtype=np.int64)
        self.i = 0
        self._t0 = 0

    def start(self) -> None:
        self._t0 = time.perf_counter_ns()

    def stop(self) -> None:
        self.record(time.perf_counter_ns() - self._t0)

    def record(self, ns: int) -> None:
        """Add a duration measured elsewhere (ignored once full)."""
        if self.i < len(self.samples):
            self.samples[self.i] = ns
            self.i += 1

    @property
    def full(self) -> bool:
        return self.i >= len(self.samples)

    def summary(self) -> dict[str, float]:
        return summarize_ns(self.samples[: self.i])
