"""Calibrated state confidence: a ViTLR detection's raw score -> P(a real light with this state).

The raw score of a detection is the sigmoid of its state logit (:func:`tlsim.vitlr.postprocess.decode`).
Training pushes it towards 1 for matched queries and 0 for the rest, which is no promise that a
detection scoring 0.8 is right 80 % of the time. :class:`StateCalibration` maps the raw score
(and, for the per-state methods, the state) to that probability, fitted on a held-out split by
``python -m tlsim.vitlr.calibrate``:

* ``platt``: ``p = sigmoid(a * logit(raw) + b)``, one ``(a, b)`` for all states (temperature
  scaling plus a bias); ``platt-state``: one ``(a, b)`` per state;
* ``isotonic``: pool-adjacent-violators on the raw score, linear between the pooled blocks'
  centres; ``isotonic-state``: one such curve per state.

Every map is non-decreasing in the raw score (Platt slopes are kept positive), so within a state
it never reorders detections. The per-state methods may reorder two detections of different
states; nothing downstream ranks across states (the selector matches by position, the arbiter
averages the chosen detection's score), and NMS is per state anyway.

``calibration.json`` (:meth:`StateCalibration.save`) holds the map and, under ``report``, the
figures it was fitted with (ECE raw, calibrated, cross-validated; detections).
"""

from __future__ import annotations

import io
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from tlsim.errors import ConfigError
from tlsim.fsutil import atomic_write_bytes, atomic_write_text

#: The file a model folder's calibration lives in.
CALIBRATION_FILE = "calibration.json"
#: The methods :func:`fit_calibration` knows.
METHODS = ("platt", "platt-state", "isotonic", "isotonic-state")
#: A per-state fit needs at least this many detections of the state, and both outcomes among
#: them; a state with fewer uses the shared map (a handful of points fits noise).
MIN_PER_STATE = 30
#: Calibrated probabilities stay inside [EPS, 1 - EPS]: a finite sample never proves certainty.
EPS = 1e-3
_FORMAT_VERSION = 1
_KEYS = {"version", "method", "states", "params", "report"}


class CalibrationError(ConfigError):
    """A ``calibration.json`` is unreadable, malformed or does not fit the model."""


def _logit(p: np.ndarray) -> np.ndarray:
    p = np.clip(np.asarray(p, dtype=np.float64), 1e-7, 1 - 1e-7)
    return np.log(p) - np.log1p(-p)


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * np.asarray(x, dtype=np.float64)))


@dataclass(frozen=True)
class PlattMap:
    """``p = sigmoid(a * logit(raw) + b)``; ``a`` > 0 keeps it increasing."""

    a: float
    b: float

    def __call__(self, raw: np.ndarray) -> np.ndarray:
        return _sigmoid(self.a * _logit(raw) + self.b)

    def to_json(self) -> dict:
        return {"a": self.a, "b": self.b}


@dataclass(frozen=True)
class IsotonicMap:
    """A non-decreasing piecewise-linear map through knots ``(x[i], y[i])``, flat outside them.

    Attributes:
        x: raw scores of the pooled blocks' centres, strictly increasing.
        y: the blocks' fraction correct, non-decreasing.
    """

    x: tuple[float, ...]
    y: tuple[float, ...]

    def __call__(self, raw: np.ndarray) -> np.ndarray:
        return np.interp(np.asarray(raw, dtype=np.float64), self.x, self.y)

    def to_json(self) -> dict:
        return {"x": list(self.x), "y": list(self.y)}


@dataclass(frozen=True)
class StateCalibration:
    """A fitted raw-score -> probability map, shared by all states or one per state.

    Attributes:
        method: one of :data:`METHODS`.
        states: the model's state names in index order (``config.json``'s state set).
        shared: the map of every state without its own (all of them for the shared methods).
        per_state: state name -> its own map (the per-state methods; states with too few
            detections are absent and use ``shared``).
    """

    method: str
    states: tuple[str, ...]
    shared: PlattMap | IsotonicMap
    per_state: tuple[tuple[str, PlattMap | IsotonicMap], ...] = ()

    def map_of(self, state: int | str) -> PlattMap | IsotonicMap:
        """The map applied to detections of ``state`` (an index into :attr:`states`, or its name)."""
        name = self.states[state] if isinstance(state, (int, np.integer)) else state
        return dict(self.per_state).get(name, self.shared)

    def apply(self, scores, states=None) -> np.ndarray:
        """Calibrated probabilities in [EPS, 1 - EPS] for raw ``scores`` in [0, 1].

        Args:
            scores: (d,) raw scores (sigmoid of the state logit).
            states: (d,) state indices into :attr:`states`; needed by the per-state methods
                (None: every detection gets the shared map).
        """
        raw = np.asarray(scores, dtype=np.float64).reshape(-1)
        out = np.empty_like(raw)
        if states is None or not self.per_state:
            out[:] = self.shared(raw)
        else:
            st = np.asarray(states).reshape(-1)
            if st.shape != raw.shape:
                raise ValueError(f"{len(st)} states for {len(raw)} scores")
            for k in np.unique(st):
                sel = st == k
                out[sel] = self.map_of(int(k))(raw[sel])
        return np.clip(out, EPS, 1 - EPS)

    def __call__(self, score: float, state: int | str | None = None) -> float:
        """One detection's calibrated probability."""
        if state is None:
            return float(self.apply([score])[0])
        return float(np.clip(self.map_of(state)(np.array([score]))[0], EPS, 1 - EPS))

    def to_json(self, report: Mapping | None = None) -> dict:
        return {
            "version": _FORMAT_VERSION,
            "method": self.method,
            "states": list(self.states),
            "params": {"shared": self.shared.to_json(), **{k: m.to_json() for k, m in self.per_state}},
            "report": dict(report or {}),
        }

    def save(self, path: str | os.PathLike, report: Mapping | None = None) -> None:
        """Write ``calibration.json`` atomically; ``report`` (figures of the fit) is kept under ``report``."""
        atomic_write_text(path, json.dumps(self.to_json(report), indent=1) + "\n")


def _fix(path: Path) -> str:
    return f"re-run `python -m tlsim.vitlr.calibrate --model {path.parent}` or delete {path} to use raw scores"


def _map_from_json(path: Path, method: str, key: str, d) -> PlattMap | IsotonicMap:
    want = {"a", "b"} if method.startswith("platt") else {"x", "y"}
    if not isinstance(d, dict) or set(d) != want:
        got = sorted(d) if isinstance(d, dict) else type(d).__name__
        raise CalibrationError(f"{path}: params.{key} has keys {got}, a {method} map has {sorted(want)}", _fix(path))
    try:
        if method.startswith("platt"):
            a, b = float(d["a"]), float(d["b"])
            if not (math.isfinite(a) and math.isfinite(b) and a > 0):
                raise ValueError("a must be positive and a, b finite")
            return PlattMap(a, b)
        x = tuple(float(v) for v in d["x"])
        y = tuple(float(v) for v in d["y"])
        if not x or len(x) != len(y) or any(b <= a for a, b in zip(x, x[1:])) or any(b < a for a, b in zip(y, y[1:])):
            raise ValueError("x must be strictly and y weakly increasing, of the same non-zero length")
        if not all(math.isfinite(v) for v in x + y):
            raise ValueError("x and y must be finite")
        return IsotonicMap(x, y)
    except (TypeError, ValueError) as err:
        raise CalibrationError(f"{path}: params.{key} is invalid ({err})", _fix(path)) from None


def load_calibration(path: str | os.PathLike) -> StateCalibration:
    """Read a ``calibration.json`` written by :meth:`StateCalibration.save`.

    Raises:
        CalibrationError: the file is unreadable, not JSON, or has missing, unknown or bad keys.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise CalibrationError(f"{path}: cannot read ({err.strerror or err})", _fix(path)) from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        where = f"line {err.lineno}: {err.msg}" if isinstance(err, json.JSONDecodeError) else "not UTF-8"
        raise CalibrationError(f"{path}: malformed JSON ({where})", _fix(path)) from None
    if not isinstance(data, dict):
        raise CalibrationError(f"{path}: holds a {type(data).__name__}, not an object", _fix(path))
    missing, unknown = sorted(_KEYS - set(data) - {"report"}), sorted(set(data) - _KEYS)
    if missing or unknown:
        what = "; ".join(
            ([f"missing key(s) {', '.join(missing)}"] if missing else [])
            + ([f"unknown key(s) {', '.join(unknown)}"] if unknown else [])
        )
        raise CalibrationError(f"{path}: {what}", _fix(path))
    if data["version"] != _FORMAT_VERSION:
        raise CalibrationError(f"{path}: version {data['version']!r}, this tlsim reads {_FORMAT_VERSION}", _fix(path))
    method = data["method"]
    if method not in METHODS:
        raise CalibrationError(f"{path}: method {method!r} is unknown (known: {', '.join(METHODS)})", _fix(path))
    states = data["states"]
    if not isinstance(states, list) or not states or not all(isinstance(s, str) for s in states):
        raise CalibrationError(f"{path}: states must be a non-empty list of state names", _fix(path))
    params = data["params"]
    if not isinstance(params, dict) or "shared" not in params:
        raise CalibrationError(f"{path}: params has no 'shared' map", _fix(path))
    extra = sorted(set(params) - {"shared"} - set(states))
    if extra:
        raise CalibrationError(f"{path}: params has maps for unknown state(s) {', '.join(extra)}", _fix(path))
    if not method.endswith("-state") and len(params) > 1:
        raise CalibrationError(f"{path}: a shared {method} calibration has per-state maps", _fix(path))
    shared = _map_from_json(path, method, "shared", params["shared"])
    per_state = tuple((s, _map_from_json(path, method, s, params[s])) for s in states if s in params)
    return StateCalibration(method, tuple(states), shared, per_state)


# -- fitting -------------------------------------------------------------------------------------


def fit_platt(scores, correct, l2: float = 1e-3, iters: int = 50) -> PlattMap:
    """Logistic regression of ``correct`` on ``logit(scores)`` (Newton steps, a small L2 on ``a - 1``
    and ``b`` so a tiny or one-sided sample stays near the identity)."""
    x = _logit(scores)
    y = np.asarray(correct, dtype=np.float64).reshape(-1)
    w = np.array([1.0, 0.0])  # (a, b): the identity map
    X = np.stack([x, np.ones_like(x)], axis=1)
    prior = np.array([1.0, 0.0])
    lam = l2 * len(y)

    def loss(w):
        z = X @ w
        # log(1 + e^z) - y z, stably
        return float(np.sum(np.logaddexp(0.0, z) - y * z) + 0.5 * lam * np.sum((w - prior) ** 2))

    current = loss(w)
    for _ in range(iters):
        p = _sigmoid(X @ w)
        grad = X.T @ (p - y) + lam * (w - prior)
        hess = (X * (p * (1 - p))[:, None]).T @ X + lam * np.eye(2)
        step = np.linalg.solve(hess, grad)
        # Backtracking: a full Newton step can overshoot when the start is far from the optimum.
        t = 1.0
        while t > 1e-6 and loss(w - t * step) > current:
            t *= 0.5
        w = w - t * step
        new = loss(w)
        if abs(current - new) < 1e-10 * max(1.0, abs(current)):
            break
        current = new
    # An inverted or flat slope would reorder or tie detections; such data carries no ranking signal.
    return PlattMap(float(max(w[0], 1e-3)), float(w[1]))


def pool_adjacent_violators(x, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Isotonic (non-decreasing) least-squares fit of ``y`` on ``x`` by pool-adjacent-violators.

    Returns:
        (centres, values, weights) of the pooled blocks: the mean ``x`` of each block (strictly
        increasing), its mean ``y`` (strictly increasing: equal neighbours are pooled) and its size.
    """
    order = np.argsort(np.asarray(x, dtype=np.float64), kind="stable")
    xs = np.asarray(x, dtype=np.float64)[order]
    ys = np.asarray(y, dtype=np.float64)[order]
    # Equal x must share one value: start from one block per distinct x.
    ux, start = np.unique(xs, return_index=True)
    counts = np.diff(np.append(start, len(xs)))
    sums_y = np.add.reduceat(ys, start) if len(xs) else np.zeros(0)
    blocks: list[list[float]] = []  # [sum_x, sum_y, n]
    for cx, sy, n in zip(ux * counts, sums_y, counts):
        blocks.append([float(cx), float(sy), float(n)])
        while len(blocks) > 1 and blocks[-2][1] / blocks[-2][2] >= blocks[-1][1] / blocks[-1][2]:
            last = blocks.pop()
            for i in range(3):
                blocks[-1][i] += last[i]
    b = np.array(blocks, dtype=np.float64).reshape(-1, 3)
    return b[:, 0] / b[:, 2], b[:, 1] / b[:, 2], b[:, 2]


def fit_isotonic(scores, correct) -> IsotonicMap:
    """:func:`pool_adjacent_violators` of ``correct`` on the raw score, as an :class:`IsotonicMap`."""
    cx, cy, _ = pool_adjacent_violators(scores, correct)
    return IsotonicMap(tuple(float(v) for v in cx), tuple(float(v) for v in cy))


def fit_calibration(scores, states, correct, state_names: Sequence[str], method: str) -> StateCalibration:
    """Fit ``method`` (one of :data:`METHODS`) to detections.

    Args:
        scores: (d,) raw scores; states: (d,) state indices into ``state_names``; correct: (d,) 0/1.
    """
    if method not in METHODS:
        raise ConfigError(f"calibration method {method!r} is unknown", f"use one of: {', '.join(METHODS)}")
    scores = np.asarray(scores, dtype=np.float64).reshape(-1)
    states = np.asarray(states, dtype=np.int64).reshape(-1)
    correct = np.asarray(correct, dtype=np.float64).reshape(-1)
    if len(scores) == 0:
        raise ConfigError("no detections to calibrate on", "use a split where the model detects lights")
    fit = fit_platt if method.startswith("platt") else fit_isotonic
    shared = fit(scores, correct)
    per_state = []
    if method.endswith("-state"):
        for k, name in enumerate(state_names):
            sel = states == k
            if sel.sum() >= MIN_PER_STATE and 0 < correct[sel].sum() < sel.sum():
                per_state.append((name, fit(scores[sel], correct[sel])))
    return StateCalibration(method, tuple(state_names), shared, tuple(per_state))


# -- measuring -----------------------------------------------------------------------------------


def reliability_bins(probs, correct, bins: int = 15) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Equal-width confidence bins over [0, 1] -> (mean confidence, fraction correct, count) per bin
    (NaN where a bin is empty); 1.0 falls in the last bin."""
    p = np.asarray(probs, dtype=np.float64).reshape(-1)
    c = np.asarray(correct, dtype=np.float64).reshape(-1)
    if p.shape != c.shape:
        raise ValueError(f"{len(p)} probabilities for {len(c)} outcomes")
    idx = np.clip((p * bins).astype(np.int64), 0, bins - 1)
    n = np.bincount(idx, minlength=bins).astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        conf = np.bincount(idx, weights=p, minlength=bins) / n
        acc = np.bincount(idx, weights=c, minlength=bins) / n
    return conf, acc, n


def expected_calibration_error(probs, correct, bins: int = 15) -> float:
    """ECE: the detection-weighted mean over equal-width bins of ``|mean confidence - fraction correct|``.

    Args:
        probs: (d,) predicted probabilities in [0, 1].
        correct: (d,) 1 where the detection was right, else 0.
        bins: equal-width bins over [0, 1].

    Returns:
        ECE in [0, 1] (0 for no detections).
    """
    conf, acc, n = reliability_bins(probs, correct, bins)
    total = n.sum()
    if total == 0:
        return 0.0
    full = n > 0
    return float(np.sum(n[full] * np.abs(conf[full] - acc[full])) / total)


def write_reliability_diagram(
    path: str | os.PathLike,
    curves: Mapping[str, tuple[Sequence[float], Sequence[float]]],
    bins: int = 15,
    title: str = "",
    note: str = "",
) -> None:
    """Reliability diagram PNG, written atomically: fraction correct against mean confidence per
    bin for each named ``(probs, correct)`` curve (ECE in the legend), and the detections per bin
    below; ``note`` (a few lines) goes in the top-left corner, where the curves of a detector seldom are."""
    import matplotlib  # lazy: only the calibration CLI draws

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: as above; after use("Agg"), so no display is needed

    fig, (ax, hx) = plt.subplots(2, 1, figsize=(6.0, 7.0), dpi=110, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    ax.plot([0, 1], [0, 1], color="0.6", linestyle="--", linewidth=1, label="perfectly calibrated")
    edges = np.linspace(0, 1, bins + 1)
    width = 1.0 / bins / max(1, len(curves))
    for i, (name, (probs, correct)) in enumerate(curves.items()):
        conf, acc, n = reliability_bins(probs, correct, bins)
        full = n > 0
        ece = expected_calibration_error(probs, correct, bins)
        line = ax.plot(conf[full], acc[full], marker="o", linewidth=1.5, label=f"{name} (ECE {ece:.3f})")[0]
        hx.bar(edges[:-1] + (i + 0.5) * width, n, width=width, color=line.get_color(), label=name)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_ylabel("fraction correct")
    ax.set_title(title or "reliability diagram")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    if note:
        ax.text(0.02, 0.98, note, transform=ax.transAxes, va="top", ha="left", fontsize=8, family="monospace")
    hx.set_xlabel(f"confidence ({bins} equal-width bins)")
    hx.set_ylabel("detections")
    hx.set_yscale("log")  # most detections sit in the top bin; the rest would be invisible
    hx.grid(True, alpha=0.3)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def model_calibration(model_dir: str | os.PathLike, states: Sequence[str]) -> StateCalibration | None:
    """``model_dir/calibration.json`` checked against the model's state names, or None when absent.

    Raises:
        CalibrationError: the file is corrupt, or was fitted for another state set.
    """
    path = Path(model_dir) / CALIBRATION_FILE
    if not path.is_file():
        return None
    cal = load_calibration(path)
    if tuple(cal.states) != tuple(states):
        raise CalibrationError(
            f"{path}: fitted for states {', '.join(cal.states)}, the model has {', '.join(states)}", _fix(path)
        )
    return cal
