"""Spherical <-> ENU conversions, the convention shared with the C core.

Frame: east-north-up (ENU), metres; x east, y north, z up.
A radar measurement (r, az, el) is relative to the radar's site:
r slant range (m), az clockwise from north (+y) toward east (rad, output in
[0, 2*pi)), el up from the horizontal (rad), so

    x = r sin(az) cos(el),  y = r cos(az) cos(el),  z = r sin(el).

All functions take and return NumPy arrays whose last axis has length 3.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

TWO_PI = 2.0 * np.pi

FloatArray = NDArray[np.float64]


def wrap_2pi(a: ArrayLike) -> FloatArray:
    """Angle(s) in radians wrapped to [0, 2*pi)."""
    w = np.mod(np.asarray(a, dtype=np.float64), TWO_PI)
    # np.mod can return exactly 2*pi for tiny negative inputs.
    return np.where(w >= TWO_PI, 0.0, w)


def wrap_pi(a: ArrayLike) -> FloatArray:
    """Angle(s) in radians wrapped to [-pi, pi)."""
    return wrap_2pi(np.asarray(a, dtype=np.float64) + np.pi) - np.pi


def cart_to_sph(d: ArrayLike) -> FloatArray:
    """ENU offset(s) (..., 3) in metres -> (r m, az rad in [0, 2pi), el rad)."""
    v = np.asarray(d, dtype=np.float64)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    horiz = np.hypot(x, y)
    r = np.hypot(horiz, z)
    az = wrap_2pi(np.arctan2(x, y))
    el = np.arctan2(z, horiz)
    return np.stack([r, az, el], axis=-1)


def sph_to_cart(m: ArrayLike) -> FloatArray:
    """(r m, az rad, el rad) (..., 3) -> ENU offset(s) in metres."""
    v = np.asarray(m, dtype=np.float64)
    r, az, el = v[..., 0], v[..., 1], v[..., 2]
    ce = np.cos(el)
    return np.stack([r * np.sin(az) * ce, r * np.cos(az) * ce, r * np.sin(el)], axis=-1)
