"""A NumPy reference implementation of the IGMSR update (paper eq. 14-18),
written for clarity, not speed: the C core (src/meanshift.c) is checked
against it to 1e-9 (tests/python/test_core.py), and the benchmark times it
on identical work (bench/bench_core.py).

Same algorithm as the C core: the weights w_i = lambda^(kappa |t_i - t_k|)
once per update; at most K iterations x <- m(x) from the previous estimate
(from the sample itself at the first one); stop when the step, in
bandwidths, is below the tolerance; restart from the weighted mean if the
kernel sum underflows. The C core evaluates the same exponential as
2^(log2 w - q log2(e) / 2) with a polynomial; the results agree to about
1e-10 relative.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

TINY = 1e-250


def igmsr_iterate(samples: np.ndarray, logw: np.ndarray | None, x0: np.ndarray,
                  h: np.ndarray, max_iterations: int, tolerance: float
                  ) -> tuple[np.ndarray, int]:
    """The mean-shift iteration over one window: samples (n, 3), natural-log
    weights (n,) or None for equal weights, start x0 (3,), bandwidth h (3,).
    Returns (estimate, iterations used)."""
    x = np.array(x0, dtype=float)
    lw = np.zeros(len(samples)) if logw is None else logw
    it = 0
    for it in range(1, max_iterations + 1):
        d = samples - x
        q = np.sum((d / h) ** 2, axis=1)
        e = np.exp(lw - 0.5 * q)
        s0 = e.sum()
        if not s0 > TINY:
            w = np.exp(lw)
            x = (w[:, None] * samples).sum(axis=0) / w.sum()
            continue
        step = (e[:, None] * d).sum(axis=0) / s0
        x = x + step
        if np.sum((step / h) ** 2) < tolerance * tolerance:
            break
    return x, it


@dataclass
class IgmsrReference:
    """The IGMSR estimator state, as the C core keeps it (fixed bandwidth)."""

    window: int
    max_iterations: int
    tolerance: float
    lam: float
    kappa: float
    h: np.ndarray
    samples: list[np.ndarray] = field(default_factory=list)
    times_us: list[int] = field(default_factory=list)
    x: np.ndarray | None = None
    iterations: int = 0

    def log_weights(self) -> np.ndarray | None:
        if self.lam == 1.0 or self.kappa == 0.0:
            return None
        t_k = self.times_us[-1]
        dt = (t_k - np.asarray(self.times_us, dtype=np.int64)) * 1e-6
        logw: np.ndarray = self.kappa * np.log(self.lam) * dt
        return logw

    def push(self, sample: np.ndarray, t_us: int) -> np.ndarray:
        self.samples.append(np.asarray(sample, dtype=float))
        self.times_us.append(int(t_us))
        if len(self.samples) > self.window:
            self.samples.pop(0)
            self.times_us.pop(0)
        x0 = self.samples[-1] if self.x is None else self.x
        self.x, self.iterations = igmsr_iterate(np.array(self.samples), self.log_weights(), x0,
                                                self.h, self.max_iterations, self.tolerance)
        return self.x
