"""A small persistent dense-QP wrapper around ``daqp.Model``.

Solves ``min 0.5 x'Hx + f'x  s.t.  lb <= x <= ub,  blo <= A x <= bup`` with a
fixed ``H`` and ``A``; only the vectors change between solves, so the
factorisation of ``H`` is reused and the active set warm-starts.
"""

from __future__ import annotations

import daqp
import numpy as np

__all__ = ["DenseQP", "EXIT_OK"]

#: daqp exit flags >= 1 mean an optimal (or soft-optimal) solution.
EXIT_OK = 1


class DenseQP:
    """Persistent QP with vector-only updates.

    Parameters
    ----------
    H : (n, n) positive definite Hessian.
    A : (mA, n) general constraint matrix (may have zero rows).
    """

    def __init__(self, H: np.ndarray, A: np.ndarray):
        self.n = H.shape[0]
        self.mA = A.shape[0]
        self.H = np.ascontiguousarray(H, dtype=float)
        self.A = np.ascontiguousarray(A.reshape(self.mA, self.n), dtype=float)
        m = self.n + self.mA
        self._bup = np.zeros(m)
        self._blo = np.zeros(m)
        self._model = daqp.Model()
        self._setup = False
        self.last_exitflag = 0
        self.last_iterations = 0

    def solve(self, f: np.ndarray, lb: np.ndarray, ub: np.ndarray,
              blo: np.ndarray | None = None, bup: np.ndarray | None = None) -> tuple[np.ndarray, int]:
        """Solve for the given vectors. Returns ``(x, exitflag)``; check ``exitflag >= 1``."""
        n = self.n
        self._blo[:n], self._bup[:n] = lb, ub
        if self.mA:
            self._blo[n:], self._bup[n:] = blo, bup
        if not self._setup:
            flag, _ = self._model.setup(self.H, f, self.A, self._bup, self._blo)
            if flag < 0:
                self.last_exitflag = int(flag)
                return np.full(n, np.nan), int(flag)
            self._setup = True
        else:
            self._model.update(f=f, bupper=self._bup, blower=self._blo)
        x, _, flag, info = self._model.solve()
        self.last_exitflag = int(flag)
        self.last_iterations = int(info.get("iterations", 0)) if isinstance(info, dict) else 0
        return np.asarray(x), int(flag)

    @property
    def lower(self) -> np.ndarray:
        """Lower bounds buffer ``[lb; blo]``, editable in place before :meth:`solve_in_place`."""
        return self._blo

    @property
    def upper(self) -> np.ndarray:
        """Upper bounds buffer ``[ub; bup]``, editable in place before :meth:`solve_in_place`."""
        return self._bup

    def solve_in_place(self, f: np.ndarray) -> tuple[np.ndarray, int]:
        """Solve with the bounds currently in :attr:`lower` / :attr:`upper` (no copies)."""
        if not self._setup:
            flag, _ = self._model.setup(self.H, f, self.A, self._bup, self._blo)
            if flag < 0:
                self.last_exitflag = int(flag)
                return np.full(self.n, np.nan), int(flag)
            self._setup = True
        else:
            self._model.update(f=f, bupper=self._bup, blower=self._blo)
        x, _, flag, _ = self._model.solve()
        self.last_exitflag = flag
        return x, flag

    def reset(self) -> None:
        """Drop the warm start (next solve re-runs the setup)."""
        self._model = daqp.Model()
        self._setup = False
