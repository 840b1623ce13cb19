"""Reference paths: sampled centre lines with heading, curvature and projection."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Segment", "ReferencePath", "Projection", "build_centerline", "wrap_angle"]


def wrap_angle(a: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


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
        self._xl = None  # list copies for fast scalar access in project()

    def reset(self) -> None:
        """Forget the projection hint (start searching from the path start)."""
        self._last = 0

    def project(self, x: float, y: float, psi: float) -> Projection:
        """Project a pose on the path, searching from the previous projection.

        Walks downhill in distance from the last match (the vehicle moves a few
        samples per step); after a long walk it checks with a global search.
        """
        if self._xl is None:
            self._xl, self._yl = self.x.tolist(), self.y.tolist()
            self._sl, self._psil, self._kl = self.s.tolist(), self.psi.tolist(), self.kappa.tolist()
        xl, yl = self._xl, self._yl
        n = len(xl)
        i = self._last
        d = (xl[i] - x) ** 2 + (yl[i] - y) ** 2
        steps = 0
        while i + 1 < n and steps < 200:
            dn = (xl[i + 1] - x) ** 2 + (yl[i + 1] - y) ** 2
            if dn >= d:
                break
            i, d, steps = i + 1, dn, steps + 1
        while i > 0 and steps < 200:
            dn = (xl[i - 1] - x) ** 2 + (yl[i - 1] - y) ** 2
            if dn >= d:
                break
            i, d, steps = i - 1, dn, steps + 1
        if steps >= 200:  # far from the last match: search everywhere
            i = int(np.argmin((self.x - x) ** 2 + (self.y - y) ** 2))
        self._last = i
        j = min(i, n - 2)
        if i > 0 and (x - xl[i]) * (xl[i] - xl[i - 1]) + (y - yl[i]) * (yl[i] - yl[i - 1]) < 0:
            j = i - 1
        ax, ay = xl[j], yl[j]
        tx, ty = xl[j + 1] - ax, yl[j + 1] - ay
        f = ((x - ax) * tx + (y - ay) * ty) / (tx * tx + ty * ty)
        f = 0.0 if f < 0.0 else 1.0 if f > 1.0 else f
        sl, psil, kl = self._sl, self._psil, self._kl
        st = sl[j] + f * (sl[j + 1] - sl[j])
        qx, qy = ax + f * tx, ay + f * ty
        psi_r = psil[j] + f * (psil[j + 1] - psil[j])
        k = kl[j] + f * (kl[j + 1] - kl[j])
        e_y = -(x - qx) * math.sin(psi_r) + (y - qy) * math.cos(psi_r)
        return Projection(j, st, e_y, wrap_angle(psi - psi_r), k)

    def curvature_at(self, stations: np.ndarray) -> np.ndarray:
        """Curvature at arc lengths (clamped to the path ends)."""
        return np.interp(stations, self.s, self.kappa)

    def heading_at(self, stations: np.ndarray) -> np.ndarray:
        """Heading at arc lengths [rad]."""
        return np.interp(stations, self.s, self.psi)

    def point_at(self, stations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position at arc lengths."""
        return np.interp(stations, self.s, self.x), np.interp(stations, self.s, self.y)
