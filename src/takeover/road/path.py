"""Reference paths: sampled centre lines with heading, curvature and projection."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Segment", "ReferencePath", "Projection", "build_centerline", "wrap_angle"]


def wrap_angle(a: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@dataclass(frozen=True)
class Segment:
    """A road piece whose curvature ramps linearly (a clothoid) or is constant."""

    length_m: float
    curvature_start_1_m: float
    curvature_end_1_m: float


@dataclass(frozen=True)
class Projection:
    """Nearest point on a path and the errors of a pose to it."""

    index: int
    station_m: float
    lateral_error_m: float   # left of the path positive
    heading_error_rad: float  # vehicle heading minus path heading
    curvature_1_m: float


def build_centerline(segments: list[Segment], ds: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Arc length ``s`` and curvature ``kappa(s)`` sampled every ``ds`` metres."""
    total = sum(seg.length_m for seg in segments)
    s = np.arange(0.0, total + ds / 2, ds)
    kappa = np.zeros_like(s)
    start = 0.0
    for seg in segments:
        m = (s >= start) & (s <= start + seg.length_m)
        frac = (s[m] - start) / seg.length_m
        kappa[m] = seg.curvature_start_1_m + frac * (seg.curvature_end_1_m - seg.curvature_start_1_m)
        start += seg.length_m
    return s, kappa


class ReferencePath:
    """A planar path sampled densely in arc length.

    Built from a centre line (``s``, ``kappa``) and a lateral offset ``d(s)``
    (left positive): the path is ``c(s) + d(s) n(s)``. Heading and curvature of
    the offset path are recomputed from its own geometry.
    """

    def __init__(self, s: np.ndarray, kappa: np.ndarray, offset: np.ndarray | None = None,
                 x0: float = 0.0, y0: float = 0.0, psi0: float = 0.0):
        ds = np.diff(s)
        psi_c = psi0 + np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * ds)])
        psi_mid = 0.5 * (psi_c[1:] + psi_c[:-1])
        xc = x0 + np.concatenate([[0.0], np.cumsum(ds * np.cos(psi_mid))])
        yc = y0 + np.concatenate([[0.0], np.cumsum(ds * np.sin(psi_mid))])
        self.center_x, self.center_y, self.center_psi = xc, yc, psi_c
        self.center_s = s
        d = np.zeros_like(s) if offset is None else np.asarray(offset, dtype=float)
        self.offset = d
        x = xc - d * np.sin(psi_c)
        y = yc + d * np.cos(psi_c)
        seg = np.hypot(np.diff(x), np.diff(y))
        self.s = np.concatenate([[0.0], np.cumsum(seg)])
        self.x, self.y = x, y
        self.psi = np.unwrap(np.arctan2(np.gradient(y), np.gradient(x)))
        self.kappa = np.gradient(self.psi, self.s)
        self.length_m = float(self.s[-1])
        self._last = 0

    def reset(self) -> None:
        """Forget the projection hint (start searching from the path start)."""
        self._last = 0

    def project(self, x: float, y: float, psi: float, window: int = 400) -> Projection:
        """Project a pose on the path, searching near the previous projection."""
        n = len(self.s)
        lo = max(self._last - window, 0)
        hi = min(self._last + window, n)
        dx = self.x[lo:hi] - x
        dy = self.y[lo:hi] - y
        i = lo + int(np.argmin(dx * dx + dy * dy))
        if i in (lo, hi - 1) and (lo > 0 or hi < n):  # left the window: global search
            d2 = (self.x - x) ** 2 + (self.y - y) ** 2
            i = int(np.argmin(d2))
        self._last = i
        j = min(max(i, 0), n - 2)
        # refine on segment j..j+1 (or j-1..j)
        if i > 0:
            tx, ty = self.x[i] - self.x[i - 1], self.y[i] - self.y[i - 1]
            proj = ((x - self.x[i]) * tx + (y - self.y[i]) * ty) / (tx * tx + ty * ty)
            j = i - 1 if proj < 0 else min(i, n - 2)
        ax, ay = self.x[j], self.y[j]
        tx, ty = self.x[j + 1] - ax, self.y[j + 1] - ay
        L2 = tx * tx + ty * ty
        f = min(max(((x - ax) * tx + (y - ay) * ty) / L2, 0.0), 1.0)
        st = self.s[j] + f * (self.s[j + 1] - self.s[j])
        px, py = ax + f * tx, ay + f * ty
        psi_r = self.psi[j] + f * (self.psi[j + 1] - self.psi[j])
        k = self.kappa[j] + f * (self.kappa[j + 1] - self.kappa[j])
        e_y = -(x - px) * np.sin(psi_r) + (y - py) * np.cos(psi_r)
        return Projection(j, float(st), float(e_y), float(wrap_angle(psi - psi_r)), float(k))

    def curvature_at(self, stations: np.ndarray) -> np.ndarray:
        """Curvature at arc lengths (clamped to the path ends)."""
        return np.interp(stations, self.s, self.kappa)

    def heading_at(self, stations: np.ndarray) -> np.ndarray:
        """Heading at arc lengths [rad]."""
        return np.interp(stations, self.s, self.psi)

    def point_at(self, stations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position at arc lengths."""
        return np.interp(stations, self.s, self.x), np.interp(stations, self.s, self.y)
