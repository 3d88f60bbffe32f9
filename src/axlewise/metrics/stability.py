"""Lateral stability margins and indices (study §5.2, eq 5.1-5.26).

Per wheel (eq 5.1-5.4): the lateral force limit left by the longitudinal force on the friction
circle, F_ylim = sqrt((mu Fz)^2 - Fx^2), and the margins to the positive and negative limits.
Per axle (eq 5.5-5.10, 5.14-5.22): wheel margins summed, the axle margin the smaller of the
two directions. Indices (eq 5.11-5.13, 5.23-5.26): axle margin / (mu Fz_axle).
"""

from __future__ import annotations

import numpy as np


def wheel_lateral_limit_n(mu: float, fz_n: np.ndarray, fx_n: np.ndarray) -> np.ndarray:
    """F_ylim,pos = sqrt((mu Fz)^2 - Fx^2) [N] (eq 5.1); 0 where Fx alone exceeds the circle."""
    return np.sqrt(np.maximum((mu * np.asarray(fz_n)) ** 2 - np.asarray(fx_n) ** 2, 0.0))


def wheel_margins_n(mu: float, fz_n: np.ndarray, fx_n: np.ndarray, fy_n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positive and negative lateral margins of one wheel [N] (eq 5.2, 5.4).

    margin_pos = F_ylim,pos - F_y (eq 5.2); margin_neg = -(F_ylim,neg - F_y) = F_ylim + F_y
    (eq 5.4 with F_ylim,neg = -F_ylim, eq 5.3). Both are >= 0 inside the friction circle.
    """
    lim = wheel_lateral_limit_n(mu, fz_n, fx_n)
    fy = np.asarray(fy_n, dtype=np.float64)
    return lim - fy, lim + fy


def axle_margin_n(mu: float, fz_lr_n, fx_lr_n, fy_lr_n) -> np.ndarray:
    """Axle margin [N]: min(sum of positive margins, |sum of negative margins|) (eq 5.5-5.7).

    ``*_lr_n`` are pairs (left, right) of arrays for the axle's two wheel ends.
    """
    pos_l, neg_l = wheel_margins_n(mu, fz_lr_n[0], fx_lr_n[0], fy_lr_n[0])
    pos_r, neg_r = wheel_margins_n(mu, fz_lr_n[1], fx_lr_n[1], fy_lr_n[1])
    return np.minimum(pos_l + pos_r, np.abs(neg_l + neg_r))


def axle_index(mu: float, fz_lr_n, fx_lr_n, fy_lr_n) -> np.ndarray:
    """Index of one axle: F_margin,axle / (mu Fz_axle) (eq 5.11, 5.12, 5.23-5.25).

    NaN where the axle carries no load (wheel lift-off of both ends).
    """
    fz_axle = np.asarray(fz_lr_n[0], dtype=np.float64) + np.asarray(fz_lr_n[1], dtype=np.float64)
    m = axle_margin_n(mu, fz_lr_n, fx_lr_n, fy_lr_n)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(fz_axle > 0, m / (mu * fz_axle), np.nan)


def study_index(axle_indices: list[np.ndarray]) -> np.ndarray:
    """The study's combined index, as written.

    Two axles: Index 3 = min(Index 1, Index 2) (eq 5.13). Three axles: Index 4 =
    min(Index 1, Index 2 + Index 3) (eq 5.26; note the *sum* of the two rear indices, so a
    tandem counts as one group whose index can exceed 1). Other topologies are not defined by
    the study: this returns the front-versus-rest generalisation min(I_1, sum of the others).
    """
    if len(axle_indices) < 2:
        raise ValueError("need at least two axles")
    if len(axle_indices) == 2:
        return np.minimum(axle_indices[0], axle_indices[1])
    rest = np.sum(np.vstack(axle_indices[1:]), axis=0)
    return np.minimum(axle_indices[0], rest)


def min_axle_index(axle_indices: list[np.ndarray]) -> np.ndarray:
    """Our variant: the smallest axle index (the weakest axle decides), for any topology."""
    return np.min(np.vstack(axle_indices), axis=0)
