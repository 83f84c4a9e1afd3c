"""The ``noisy`` perception model: seeded errors fitted from a recognizer's closed-loop selector output.

Per distance bin it holds the confusion matrix ``P(output | truth)`` over the 6 states
(UNKNOWN covers dropouts), a stickiness ``rho`` (probability that a frame repeats the previous
frame's output while the truth is unchanged -- real errors come in runs, not white noise) and a
latency [s] (the output follows the truth that long late). Parameters ship as JSON with their
provenance; ``python -m tlsim.envs.fit_noise`` refits them. ``truth`` is the error-free model (:class:`TrueState`).
"""

from __future__ import annotations

import json
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from tlsim.errors import ConfigError
from tlsim.selector.ego_lane import SelectorOutput
from tlsim.signals import SignalState

DEFAULT_PARAMS = Path(__file__).with_name("data") / "noisy_oracle.json"
N_STATES = len(SignalState)


@dataclass(frozen=True)
class NoisyOracleParams:
    """Fitted error-model parameters.

    Attributes:
        bin_edges_m: distance-bin edges [m] (``len = bins + 1``); beyond the last edge the output is UNKNOWN.
        confusion: ``(bins, 6, 6)`` row-stochastic ``P(output | truth)``.
        rho: stickiness in [0, 1).
        latency_s: output delay [s].
        provenance: how the numbers were measured.
    """

    bin_edges_m: tuple[float, ...]
    confusion: np.ndarray
    rho: float
    latency_s: float
    provenance: dict

    @classmethod
    def load(cls, path: Path = DEFAULT_PARAMS) -> "NoisyOracleParams":
        try:
            data = json.loads(Path(path).read_text())
            conf = np.asarray(data["confusion"], dtype=float)
            edges = tuple(float(e) for e in data["bin_edges_m"])
            if conf.shape != (len(edges) - 1, N_STATES, N_STATES):
                raise ValueError(f"confusion has shape {conf.shape}, expected {(len(edges) - 1, N_STATES, N_STATES)}")
            return cls(edges, conf, float(data["rho"]), float(data["latency_s"]), dict(data.get("provenance", {})))
        except (OSError, ValueError, KeyError, json.JSONDecodeError) as err:
            raise ConfigError(
                f"noisy perception parameters {path}: {err}", "refit them with `python -m tlsim.envs.fit_noise`"
            ) from None

    def to_json(self) -> str:
        return json.dumps(
            {
                "bin_edges_m": list(self.bin_edges_m),
                "confusion": np.round(self.confusion, 5).tolist(),
                "rho": round(self.rho, 4),
                "latency_s": round(self.latency_s, 4),
                "provenance": self.provenance,
            },
            indent=1,
        )


class NoisyOracle:
    """Seeded ego-lane state with realistic errors, without rendering (fast rollouts)."""

    def __init__(self, params: Optional[NoisyOracleParams] = None) -> None:
        self.params = params or NoisyOracleParams.load()
        self.reset(np.random.default_rng(0))

    def reset(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self._history: deque = deque()
        self._last: Optional[SignalState] = None
        self._last_truth: Optional[SignalState] = None
        self._agree_t: Optional[float] = None

    def select(self, true_state: Optional[SignalState], distance_m: Optional[float], t_s: float) -> SelectorOutput:
        p = self.params
        self._history.append((t_s, true_state, distance_m))
        while len(self._history) > 1 and self._history[1][0] <= t_s - p.latency_s:
            self._history.popleft()
        _, truth, dist = self._history[0]
        if truth is None or dist is None or dist > p.bin_edges_m[-1]:
            out = SignalState.UNKNOWN
        elif self._last is not None and truth == self._last_truth and self.rng.random() < p.rho:
            out = self._last
        else:
            k = int(np.clip(np.searchsorted(p.bin_edges_m, dist, side="right") - 1, 0, len(p.bin_edges_m) - 2))
            row = p.confusion[k, int(truth)]
            total = row.sum()
            out = SignalState(int(self.rng.choice(N_STATES, p=row / total))) if total > 0 else truth
        self._last, self._last_truth = out, truth
        if out != SignalState.UNKNOWN:
            self._agree_t = t_s
        conf = 0.0 if out == SignalState.UNKNOWN else 0.9
        age = float("inf") if self._agree_t is None else t_s - self._agree_t
        return SelectorOutput(out, conf, age, out, None, ())


class TrueState:
    """The ``truth`` perception: the true ego-lane state, confidence 1, no rendering."""

    def reset(self, rng: np.random.Generator) -> None:
        self._t: Optional[float] = None

    def select(self, true_state: Optional[SignalState], distance_m: Optional[float], t_s: float) -> SelectorOutput:
        state = SignalState.UNKNOWN if true_state is None else true_state
        return SelectorOutput(state, 1.0 if true_state is not None else 0.0, 0.0, state, None, ())
