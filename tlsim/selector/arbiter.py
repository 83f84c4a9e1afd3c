"""Temporal arbitration of the per-frame ego-lane state.

Rules, in order, applied to each frame's raw selection:

1. **Hold through gaps:** a frame with no selection, OFF or UNKNOWN keeps the last colour for up
   to ``hold_timeout_s`` after it was last seen; after that the output is UNKNOWN. (LED flicker,
   occlusion and missed detections are short; a real outage is not.)
2. **No yellow straight after red:** YELLOW within ``yellow_after_red_s`` of the last RED is taken
   as RED (right-hand European and US cycles never go red -> yellow; it is a misread).
3. **Hysteresis:** the output switches to a new colour only after ``confirm_frames`` consecutive
   frames agree on it; from UNKNOWN it switches at once.

Confidence is an exponential average of the scores of frames that agree with the output, and
age is the time since a frame last agreed with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from tlsim.signals import SignalState

_COLOURS = (SignalState.RED, SignalState.YELLOW, SignalState.RED_YELLOW, SignalState.GREEN)


@dataclass(frozen=True)
class ArbiterConfig:
    """Timing of the arbitration rules [s] and the hysteresis length [frames]."""

    hold_timeout_s: float = 2.0
    yellow_after_red_s: float = 1.5
    confirm_frames: int = 2
    confidence_alpha: float = 0.5


class TemporalArbiter:
    """Turns per-frame raw states into a stable ego-lane state."""

    def __init__(self, config: ArbiterConfig = ArbiterConfig()) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        self.state = SignalState.UNKNOWN
        self.confidence = 0.0
        self._last_agree_t: Optional[float] = None
        self._last_red_t: Optional[float] = None
        self._candidate: Optional[SignalState] = None
        self._candidate_n = 0

    def age_s(self, t_s: float) -> float:
        """Seconds since a frame last agreed with the output (inf if never)."""
        return float("inf") if self._last_agree_t is None else t_s - self._last_agree_t

    def update(self, raw: Optional[SignalState], score: float, t_s: float) -> SignalState:
        """Feed one frame (``raw=None`` for no selection); returns the arbitrated state."""
        cfg = self.config
        if raw == SignalState.RED or raw == SignalState.RED_YELLOW:
            self._last_red_t = t_s
        if raw == SignalState.YELLOW and self._last_red_t is not None and t_s - self._last_red_t < cfg.yellow_after_red_s:
            raw = SignalState.RED
        if raw not in _COLOURS:
            self._candidate, self._candidate_n = None, 0
            if self.state in _COLOURS and self.age_s(t_s) > cfg.hold_timeout_s:
                self.state, self.confidence = SignalState.UNKNOWN, 0.0
            elif self.state in _COLOURS:
                self.confidence *= 0.9
            return self.state
        if raw == self.state:
            self._candidate, self._candidate_n = None, 0
            self._agree(score, t_s)
            return self.state
        if raw == self._candidate:
            self._candidate_n += 1
        else:
            self._candidate, self._candidate_n = raw, 1
        if self.state == SignalState.UNKNOWN or self._candidate_n >= cfg.confirm_frames:
            self.state = raw
            self.confidence = 0.0
            self._candidate, self._candidate_n = None, 0
            self._agree(score, t_s)
        return self.state

    def _agree(self, score: float, t_s: float) -> None:
        a = self.config.confidence_alpha
        self.confidence = (1 - a) * self.confidence + a * float(score) if self.confidence else float(score)
        self._last_agree_t = t_s
