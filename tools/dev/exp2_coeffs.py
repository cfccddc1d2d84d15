#!/usr/bin/env python3
"""Coefficients of the polynomial 2^f ~ p(f) on f in [-1/2, 1/2] used by
src/meanshift.c (rr_ms_exp2_neg), and their maximum relative error.

Near-minimax: interpolation at Chebyshev nodes, refined by a few iterations
of a simple Remez-style reweighted least squares on the relative error.
Rerun: .venv/bin/python tools/dev/exp2_coeffs.py
"""
import numpy as np


def fit(degree: int) -> np.ndarray:
    x = np.cos(np.pi * (np.arange(4000) + 0.5) / 4000) * 0.5
    y = np.exp2(x)
    w = np.ones_like(x)
    coef = np.zeros(degree + 1)
    for _ in range(60):
        A = np.vander(x, degree + 1, increasing=True) / y[:, None]
        coef, *_ = np.linalg.lstsq(A * w[:, None], w, rcond=None)
        err = np.abs(np.polyval(coef[::-1], x) / y - 1)
        w = w * (1 + err / err.max()) ** 2
        w /= w.max()
    return coef


def max_rel_err(coef: np.ndarray) -> float:
    x = np.linspace(-0.5, 0.5, 200001)
    return float(np.max(np.abs(np.polyval(coef[::-1], x) / np.exp2(x) - 1)))


if __name__ == "__main__":
    for deg in (5, 6, 7, 8):
        c = fit(deg)
        c[0] = 1.0  # exact at f = 0, so integer arguments come out exact
        print(f"degree {deg}: max relative error {max_rel_err(c):.3e}")
        for i, v in enumerate(c):
            print(f"  c{i} = {v!r}")
