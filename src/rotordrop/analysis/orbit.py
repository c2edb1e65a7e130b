"""Orbit analysis: least-squares ellipse fit and whirl classification.

Both functions work on plain numpy arrays (SI units in, the same units out) so that they can
be used on a result dataset (see :mod:`rotordrop.analysis.metrics`) or on measured data.
The exact rules are documented in ``docs/metrics.md``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "fit_ellipse",
    "fit_ellipse_blocks",
    "WhirlSums",
    "whirl",
    "whirl_windows",
    "steady_rotation",
    "WHIRL_TYPES",
    "WHIRL_REGIMES",
    "CONTACT_FRACTION_MOSTLY",
    "MIN_REVOLUTIONS",
    "MIN_FREQUENCY_RATIO",
    "MIN_COHERENCE",
    "ANGLE_RADIUS_FRACTION",
    "MIN_DIRECT_POINTS",
    "MAX_FIT_TO_SPAN",
]

#: The whirl types :func:`whirl` can return.
WHIRL_TYPES = ("none", "bouncing", "forward", "backward", "rub")
#: The regimes of the per-sample classification (rotordrop.assess.whirl), in the order of
#: their integer codes 0..5 (docs/assessment.md §7).
WHIRL_REGIMES = (
    "free_flight",
    "bouncing",
    "rub",
    "backward_whirl",
    "forward_whirl",
    "forward_whirl_locked",
)

#: a rotor whose mean spin is slower than this [rad/s] (≈ 10 r/min) does not spin: its orbit has
#: no frequency ratio and no whirl direction (a drop at drop.speed = 0, whose spin is rounding).
MIN_SPIN = 1.0
#: contact fraction at or above which the orbit is "mostly in contact" (rub vs bouncing).
CONTACT_FRACTION_MOSTLY = 0.5
#: a steady rotation needs at least this many net revolutions of the orbit ...
MIN_REVOLUTIONS = 1.0
#: ... a mean rate of at least this fraction of the mean spin speed (in magnitude) ...
MIN_FREQUENCY_RATIO = 0.01
#: ... and a coherence |net angle| / (total absolute angle travelled) of at least this.
MIN_COHERENCE = 0.5
#: samples closer to the centre than this fraction of the clearance carry no angle
#: information (their polar angle is noise) and are left out of the rotation measure.
ANGLE_RADIUS_FRACTION = 0.05
#: fewer points than this: principal-component fallback instead of the direct fit.
MIN_DIRECT_POINTS = 6
#: a direct fit whose major axis exceeds this multiple of the data's span is rejected
#: (near-collinear data give huge, meaningless ellipses) -> principal-component fallback.
MAX_FIT_TO_SPAN = 3.0


# --------------------------------------------------------------------------------------
# ellipse fit
# --------------------------------------------------------------------------------------


def _clean_xy(x, y):
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.shape != y.shape:
        raise ValueError(f"x and y must have the same length ({x.size} != {y.size})")
    ok = np.isfinite(x) & np.isfinite(y)
    return x[ok], y[ok]


def _nan_ellipse(method: str = "none") -> dict:
    nan = float("nan")
    return dict(center_x=nan, center_y=nan, major=nan, minor=nan, angle=nan, method=method)


def _wrap_axis_angle(a: float) -> float:
    """Angle of an axis (direction without sign) in (-pi/2, pi/2]."""
    a = math.fmod(a, math.pi)
    if a <= -math.pi / 2:
        a += math.pi
    elif a > math.pi / 2:
        a -= math.pi
    return a


def _pca_ellipse(cx: float, cy: float, cov: np.ndarray, n: int) -> dict:
    """Principal-component fallback: full axes 2*sqrt(2)*sigma along the principal axes of the
    points' covariance `cov` (2 x 2, about their mean (cx, cy); n points).

    For points spread evenly in phase over an ellipse with semi-axes a, b the standard
    deviations along the axes are a/sqrt(2), b/sqrt(2), so 2*sqrt(2)*sigma is the full axis.
    """
    if n == 1:
        return dict(center_x=cx, center_y=cy, major=0.0, minor=0.0, angle=0.0, method="pca")
    w, v = np.linalg.eigh(cov)  # ascending
    w = np.clip(w, 0.0, None)
    major = 2.0 * math.sqrt(2.0) * math.sqrt(w[1])
    minor = 2.0 * math.sqrt(2.0) * math.sqrt(w[0])
    angle = _wrap_axis_angle(math.atan2(v[1, 1], v[0, 1])) if major > minor else 0.0
    return dict(center_x=cx, center_y=cy, major=major, minor=minor, angle=angle, method="pca")


def _scatter(u: np.ndarray, v: np.ndarray):
    """(S1, S2, S3) of the direct fit: the scatter matrices of (u², uv, v²) and (u, v, 1)."""
    D1 = np.column_stack([u * u, u * v, v * v])
    D2 = np.column_stack([u, v, np.ones_like(u)])
    return np.stack([D1.T @ D1, D1.T @ D2, D2.T @ D2])


def _direct_fit(S1, S2, S3):
    """Fitzgibbon/Pilu/Fisher direct ellipse fit in the numerically stable form of
    Halir & Flusser (1998), from the scatter matrices of :func:`_scatter`. Returns conic
    coefficients (A, B, C, D, E, F) of A u^2 + B uv + C v^2 + D u + E v + F = 0, or None."""
    try:
        T = -np.linalg.solve(S3, S2.T)
    except np.linalg.LinAlgError:
        return None
    M = S1 + S2 @ T
    # premultiply by inv(C1), C1 = [[0, 0, 2], [0, -1, 0], [2, 0, 0]]
    M = np.vstack([M[2] / 2.0, -M[1], M[0] / 2.0])
    try:
        evals, evecs = np.linalg.eig(M)
    except np.linalg.LinAlgError:
        return None
    evecs = np.real(evecs)
    cond = 4.0 * evecs[0] * evecs[2] - evecs[1] ** 2
    good = np.flatnonzero(cond > 0)
    if good.size == 0:
        return None
    # exactly one eigenvector satisfies the constraint in exact arithmetic; with noise take
    # the one with the smallest |eigenvalue| (the least-squares minimiser).
    k = good[np.argmin(np.abs(np.real(evals[good])))]
    a1 = evecs[:, k]
    return np.concatenate([a1, T @ a1])


def _conic_to_ellipse(coef):
    A, B, C, D, E, F = (float(c) for c in coef)
    Q = np.array([[A, B / 2.0], [B / 2.0, C]])
    try:
        c0 = np.linalg.solve(2.0 * Q, [-D, -E])
    except np.linalg.LinAlgError:
        return None
    F0 = F + 0.5 * (D * c0[0] + E * c0[1])
    lam, vec = np.linalg.eigh(Q)  # ascending
    if lam[0] * lam[1] <= 0:
        return None
    s = -F0 / lam
    if np.any(s <= 0) or not np.all(np.isfinite(s)):
        return None
    semi = np.sqrt(s)
    i_major = int(np.argmax(semi))
    major, minor = 2.0 * float(semi[i_major]), 2.0 * float(semi[1 - i_major])
    angle = math.atan2(vec[1, i_major], vec[0, i_major])
    return float(c0[0]), float(c0[1]), float(major), float(minor), _wrap_axis_angle(angle)


def fit_ellipse(x, y) -> dict:
    """Least-squares ellipse through the points (x, y).

    Direct method of Fitzgibbon, Pilu & Fisher (1999) in the numerically stable form of
    Halir & Flusser (1998), applied to centred and scaled data. Returns a dict with
    ``center_x``, ``center_y`` (input unit), ``major``, ``minor`` (FULL axis lengths, i.e.
    diameters, input unit; major >= minor), ``angle`` (direction of the major axis from +x,
    rad, in (-pi/2, pi/2]; 0 for a circle) and ``method`` (``"direct"`` or ``"pca"``).

    Fallback to principal components (full axes 2*sqrt(2)*sigma) for fewer than
    ``MIN_DIRECT_POINTS`` finite points, a degenerate (e.g. collinear) set, a conic that is
    not an ellipse, or a fitted major axis longer than ``MAX_FIT_TO_SPAN`` times the data
    span. NaN/inf points are dropped; no points gives all-NaN values.
    """
    return fit_ellipse_blocks(lambda: iter([(x, y)]))


def fit_ellipse_blocks(blocks) -> dict:
    """:func:`fit_ellipse` of the points of a sequence of blocks: `blocks()` returns a fresh
    iterator of (x, y) array pairs (it is called three times: the mean, the spread and the
    scatter matrices are sums over the blocks), so a long orbit is fitted block by block."""

    def total(fn, shape):
        return sum((fn(*_clean_xy(x, y)) for x, y in blocks()), start=np.zeros(shape))

    n, sx, sy = total(lambda x, y: np.array([x.size, np.sum(x), np.sum(y)], dtype=float), 3)
    n = int(n)
    if n == 0:
        return _nan_ellipse()
    mx, my = sx / n, sy / n
    sxx, syy, sxy, *box = _spread(blocks, mx, my)
    cov = np.array([[sxx, sxy], [sxy, syy]]) / n
    if n < MIN_DIRECT_POINTS:
        return _pca_ellipse(mx, my, cov, n)
    scale = float(max(math.sqrt(sxx / n), math.sqrt(syy / n)))
    if not scale > 0 or not math.isfinite(scale):
        return _pca_ellipse(mx, my, cov, n)
    S = total(lambda x, y: _scatter((x - mx) / scale, (y - my) / scale), (3, 3, 3))
    coef = _direct_fit(*S)
    res = _conic_to_ellipse(coef) if coef is not None else None
    if res is None:
        return _pca_ellipse(mx, my, cov, n)
    cu, cv, major, minor, angle = res
    ptp_u, ptp_v = (box[1] - box[0]) / scale, (box[3] - box[2]) / scale
    span = max(ptp_u, ptp_v, np.hypot(ptp_u, ptp_v))
    if not (major <= MAX_FIT_TO_SPAN * span):
        return _pca_ellipse(mx, my, cov, n)
    if major - minor <= 1e-9 * major:
        angle = 0.0
    return dict(
        center_x=mx + scale * cu,
        center_y=my + scale * cv,
        major=scale * major,
        minor=scale * minor,
        angle=angle,
        method="direct",
    )


def _spread(blocks, mx, my):
    """Sums of (x−mx)², (y−my)², (x−mx)(y−my) over the blocks' finite points, and their box
    (min x, max x, min y, max y)."""
    sxx = syy = sxy = 0.0
    lo_x = lo_y = math.inf
    hi_x = hi_y = -math.inf
    for x, y in blocks():
        x, y = _clean_xy(x, y)
        if not x.size:
            continue
        dx, dy = x - mx, y - my
        sxx, syy, sxy = sxx + np.sum(dx * dx), syy + np.sum(dy * dy), sxy + np.sum(dx * dy)
        lo_x, hi_x = min(lo_x, np.min(x)), max(hi_x, np.max(x))
        lo_y, hi_y = min(lo_y, np.min(y)), max(hi_y, np.max(y))
    return float(sxx), float(syy), float(sxy), lo_x, hi_x, lo_y, hi_y


# --------------------------------------------------------------------------------------
# whirl classification
# --------------------------------------------------------------------------------------


def _interval_weights(t: np.ndarray) -> np.ndarray:
    """Time each sample stands for (left-rectangle: sample i holds over [t_i, t_{i+1}))."""
    if t.size < 2:
        return np.ones_like(t)
    dt = np.diff(t)
    return np.append(dt, dt[-1])


def steady_rotation(revolutions, ratio, coherence, min_revolutions=MIN_REVOLUTIONS):
    """The steady-rotation test of :func:`whirl` (scalars or arrays): at least
    `min_revolutions` net turns, a finite rate ratio of at least MIN_FREQUENCY_RATIO in
    magnitude and a coherence of at least MIN_COHERENCE."""
    ratio = np.asarray(ratio, dtype=float)
    return (
        (np.abs(revolutions) >= min_revolutions)
        & np.isfinite(ratio)
        & (np.abs(np.nan_to_num(ratio)) >= MIN_FREQUENCY_RATIO)
        & (np.asarray(coherence) >= MIN_COHERENCE)
    )


def whirl(x, y, t, spin_speed, contact=None, clearance=None) -> dict:
    """Classify the orbit (x, y)(t) of a rotor in a clearance after its first contact.

    Parameters: ``x``, ``y`` the orbit (m) relative to the clearance centre; ``t`` time (s);
    ``spin_speed`` rotor spin speed (rad/s, array over t or scalar; positive = about +z);
    ``contact`` the contact flag over t (truthy = touching); if None, contact is
    ``hypot(x, y) >= clearance``; ``clearance`` the radial clearance (m), used for that and to
    leave samples with ``hypot(x, y) < ANGLE_RADIUS_FRACTION * clearance`` out of the
    rotation measure.

    Returns ``dict(type, frequency_ratio, contact_fraction, revolutions)``:

    - window: from the first contact sample to the end of the record;
    - ``contact_fraction``: time-weighted share of the window in contact (0 if never);
    - ``revolutions``: net turns of the orbit's unwrapped polar angle over the window
      (signed, + = counter-clockwise about +z);
    - ``frequency_ratio``: mean rate of the unwrapped polar angle (net change / duration)
      divided by the mean spin speed over the window (signed: > 0 turning with the spin);
      NaN without contact, with fewer than 2 usable samples, or with zero mean spin;
    - ``type``: ``none`` if never in contact; otherwise the rotation is *steady* when
      |revolutions| >= MIN_REVOLUTIONS, |frequency_ratio| >= MIN_FREQUENCY_RATIO and
      coherence (|net angle| / total absolute angle travelled) >= MIN_COHERENCE; steady ->
      ``forward`` (ratio > 0) or ``backward`` (ratio < 0); not steady -> ``rub`` if
      contact_fraction >= CONTACT_FRACTION_MOSTLY, else ``bouncing``.

    The polar angle is unwrapped sample to sample, so the output rate must resolve the whirl
    (less than half a turn between samples), otherwise the rate is aliased.
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    t = np.asarray(t, dtype=float).ravel()
    if not (x.shape == y.shape == t.shape):
        raise ValueError("x, y and t must have the same length")
    spin = np.broadcast_to(np.asarray(spin_speed, dtype=float), t.shape).astype(float)
    r = np.hypot(x, y)
    if contact is None:
        if clearance is None:
            raise ValueError("give contact or clearance")
        c = np.nan_to_num(r, nan=-np.inf) >= float(clearance)
    else:
        c = np.broadcast_to(np.asarray(contact), t.shape)
        c = np.nan_to_num(c.astype(float), nan=0.0) > 0.5

    if t.size == 0 or not np.any(c):
        return WhirlSums(clearance).result()
    i0 = int(np.argmax(c))
    sums = WhirlSums(clearance)
    sums.add(t[i0:], x[i0:], y[i0:], c[i0:], spin[i0:])
    return sums.result()


def _unwrapped_steps(dd: np.ndarray) -> np.ndarray:
    """The steps of np.unwrap for the raw angle steps dd: each taken into [-pi, pi]."""
    ddmod = np.mod(dd + math.pi, 2.0 * math.pi) - math.pi
    ddmod[(ddmod == -math.pi) & (dd > 0)] = math.pi
    return np.where(np.abs(dd) < math.pi, dd, ddmod)


class WhirlSums:
    """The sums :func:`whirl` classifies, added block by block over the window (samples in time
    order from the first contact on), so a long record is classified chunk by chunk: the
    time-weighted contact, the orbit's unwrapped angle (net and travelled) over the samples that
    carry one, and the mean spin."""

    def __init__(self, clearance=None):
        self.clearance = None if clearance is None else float(clearance)
        self.n = 0
        self.w = self.wc = 0.0  # time, and time in contact, of the samples before the last
        self.prev = None  # the last sample (t, contact): its weight is known at the next one
        self.last_dt = None
        self.angle = None  # the last usable sample's (t, raw polar angle)
        self.t_first = None
        self.net = self.travelled = 0.0
        self.spin_sum, self.spin_n = 0.0, 0
        self.n_ok = 0  # samples that carry an angle

    def add(self, t, x, y, contact, spin) -> None:
        """Samples of the window: t [s], x, y [m], contact flags (bool), spin [rad/s]."""
        if not t.size:
            return
        tt = t if self.prev is None else np.concatenate(([self.prev[0]], t))
        cc = contact if self.prev is None else np.concatenate(([self.prev[1]], contact))
        dt = np.diff(tt)
        self.w += float(np.sum(dt))
        self.wc += float(np.sum(dt * cc[:-1]))
        if dt.size:
            self.last_dt = float(dt[-1])
        self.prev, self.n = (float(t[-1]), bool(contact[-1])), self.n + t.size
        r = np.hypot(x, y)
        ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(t)
        if self.clearance is not None and self.clearance > 0:
            ok &= r >= ANGLE_RADIUS_FRACTION * self.clearance
        else:
            ok &= r > 0
        phi, tp = np.arctan2(y[ok], x[ok]), t[ok]
        self.n_ok += int(np.count_nonzero(ok))
        if self.angle is not None:
            phi, tp = np.concatenate(([self.angle[1]], phi)), np.concatenate(([self.angle[0]], tp))
        if phi.size:
            steps = _unwrapped_steps(np.diff(phi))
            self.net += float(np.sum(steps))
            self.travelled += float(np.sum(np.abs(steps)))
            self.t_first = tp[0] if self.t_first is None else self.t_first
            self.angle = (float(tp[-1]), float(phi[-1]))
        s = np.asarray(spin, dtype=float)
        self.spin_sum += float(np.sum(s[np.isfinite(s)]))
        self.spin_n += int(np.count_nonzero(np.isfinite(s)))

    def result(self) -> dict:
        """The dict of :func:`whirl`."""
        nan = float("nan")
        if self.n == 0:
            return dict(type="none", frequency_ratio=nan, contact_fraction=0.0, revolutions=0.0)
        if self.n == 1:  # one sample stands for itself
            contact_fraction = float(self.prev[1])
        else:  # the last sample holds as long as the step before it
            w = self.w + self.last_dt
            wc = self.wc + self.last_dt * self.prev[1]
            contact_fraction = wc / w if w > 0 else 1.0
        ratio, revolutions, coherence = nan, 0.0, 0.0
        if self.n_ok >= 2:
            revolutions = self.net / (2.0 * math.pi)
            coherence = abs(self.net) / self.travelled if self.travelled > 0 else 0.0
            duration = float(self.angle[0] - self.t_first)
            mean_spin = self.spin_sum / self.spin_n if self.spin_n else nan
            if duration > 0 and math.isfinite(mean_spin) and abs(mean_spin) >= MIN_SPIN:
                ratio = (self.net / duration) / mean_spin
        if steady_rotation(revolutions, ratio, coherence):
            kind = "forward" if ratio > 0 else "backward"
        elif contact_fraction >= CONTACT_FRACTION_MOSTLY:
            kind = "rub"
        else:
            kind = "bouncing"
        return dict(
            type=kind,
            frequency_ratio=float(ratio),
            contact_fraction=contact_fraction,
            revolutions=float(revolutions),
        )


def _window_sums(t, values, half):
    """Sums of each column of `values` (n, k) over the samples within ±half of each sample."""
    lo = np.searchsorted(t, t - half, side="left")
    hi = np.searchsorted(t, t + half, side="right")
    c = np.vstack([np.zeros((1, values.shape[1])), np.cumsum(values, axis=0)])
    return (c[hi] - c[lo]).T


def _ratio(a, b, empty=0.0):
    return np.divide(a, b, out=np.full(a.shape, empty), where=b != 0)


def whirl_windows(t, x, y, spin, contact, slip, clearance, window) -> dict:
    """The quantities of :func:`whirl` per sample, over a centred window of `window` [s]
    instead of the whole record (docs/assessment.md §7): ``contact_share``,
    ``revolutions`` (net turns of the orbit's polar angle), ``ratio`` (its mean rate over the
    mean spin, signed; NaN where the mean spin is below MIN_SPIN), ``coherence``, ``mean_slip`` (mean of `slip` [m/s]
    over the window's contact samples; inf without contact) and ``n_contact`` (contact
    samples). Arrays over t; `contact` flags and `slip` over t, the rest as for :func:`whirl`
    (samples nearer the centre than ANGLE_RADIUS_FRACTION × clearance carry no angle)."""
    t = np.asarray(t, dtype=float)
    c = np.nan_to_num(np.asarray(contact, dtype=float), nan=0.0) > 0.5
    seen = np.nan_to_num(np.hypot(x, y)) >= ANGLE_RADIUS_FRACTION * clearance  # else no angle
    dphi = np.append(np.diff(np.unwrap(np.nan_to_num(np.arctan2(y, x)))), 0.0)
    dphi[~(seen & np.roll(seen, -1))] = 0.0
    dt = np.append(np.diff(t), 0.0)
    s = np.nan_to_num(np.asarray(slip, dtype=float))
    w = np.nan_to_num(np.broadcast_to(np.asarray(spin, dtype=float), t.shape))
    cols = np.column_stack([dt * c, dt, dphi, np.abs(dphi), dt * w, s * c, c])
    contact_time, span, net, travelled, spin_time, slip_sum, n_contact = _window_sums(
        t, cols, window / 2
    )
    return {
        "contact_share": np.where(span > 0, _ratio(contact_time, span), n_contact > 0),
        "revolutions": net / (2.0 * math.pi),
        "ratio": np.where(
            np.abs(spin_time) >= MIN_SPIN * span, _ratio(net, spin_time, np.nan), np.nan
        ),
        "coherence": _ratio(np.abs(net), travelled),
        "mean_slip": _ratio(slip_sum, n_contact, np.inf),
        "n_contact": n_contact,
    }
