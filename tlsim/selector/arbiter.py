"""Temporal arbitration of the per-frame ego-lane state.

Rules, in order, applied to each frame's raw selection:

1. **Hold through gaps:** a frame with no selection, OFF or UNKNOWN keeps the last colour for up
   to ``hold_timeout_s`` after it was last seen; after that the output is UNKNOWN. (LED flicker,
   occlusion and missed detections are short; a real outage is not.)
2. **No yellow straight after red:** YELLOW within ``yellow_after_red_s`` of the last RED is taken
   as RED (right-hand European and US cycles never go red -> yellow; it is a misread).
3. **Hysteresis:** the output switches to a new colour only after ``confirm_frames`` consecutive
   frames agree on it; from UNKNOWN it switches at once (except to GREEN: rule 4).
4. **Green needs longer evidence:** a switch to GREEN when the last colour output was not GREEN
   (RED, YELLOW, RED_YELLOW, or no colour yet since the reset; an UNKNOWN in between does not
   count) also needs the GREEN frames to span ``green_confirm_s``, when the governing head is
   within ``green_confirm_range_m`` or its distance is unknown. Frames with no colour in
   between (missed detections, OFF) do not break the run unless GREEN is unseen for more than
   ``green_max_gap_s``; another colour breaks it. Seeing GREEN again after a gap in a GREEN (a
   truck ahead hiding the head) follows rule 3. Why: a wrong GREEN is the one misread that makes
   a stopping car go (with a fine-tuned ViTLR-3 in the suite, a red arrow read GREEN for half a
   second 3 m before the line, and the car ran the red), while a late true GREEN costs under a
   second of waiting (the judge allows 3 s to pull away at a new green). Farther out a false
   GREEN is recoverable (the car can still stop when the next frames read red again), and a
   slower approach there only shifts when the car meets the next change. Switches to RED,
   RED_YELLOW and YELLOW keep rule 3: erring towards stopping is safe.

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
    """Timing of the arbitration rules [s] and the hysteresis length [frames] (rules 1-4 above)."""

    hold_timeout_s: float = 2.0
    yellow_after_red_s: float = 1.5
    confirm_frames: int = 2
    confidence_alpha: float = 0.5
    green_confirm_s: float = 0.8
    green_max_gap_s: float = 0.5
    green_confirm_range_m: float = 30.0


class TemporalArbiter:
    """Turns per-frame raw states into a stable ego-lane state."""

    def __init__(self, config: ArbiterConfig = ArbiterConfig()) -> None:
        self.config = config
        #: When a list, every update's inputs are appended to it: ``[t_s, raw, score, distance, crowd]``
        #: (for :mod:`tlsim.selector.replay`).
        self.trace: Optional[list] = None
        self.reset()

    def reset(self) -> None:
        self.state = SignalState.UNKNOWN
        self.confidence = 0.0
        self._last_agree_t: Optional[float] = None
        self._last_red_t: Optional[float] = None
        self._candidate: Optional[SignalState] = None
        self._candidate_n = 0
        self._candidate_t0 = 0.0
        self._candidate_last_t = 0.0
        self._last_colour: Optional[SignalState] = None

    def age_s(self, t_s: float) -> float:
        """Seconds since a frame last agreed with the output (inf if never)."""
        return float("inf") if self._last_agree_t is None else t_s - self._last_agree_t

    def update(
        self,
        raw: Optional[SignalState],
        score: float,
        t_s: float,
        head_distance_m: Optional[float] = None,
        crowd: int = 0,
    ) -> SignalState:
        """Feed one frame (``raw=None`` for no selection); returns the arbitrated state.

        ``head_distance_m`` is the distance to the nearest governing head [m] (None = unknown,
        e.g. it is out of view close to the line): rule 4 applies within
        ``green_confirm_range_m`` of it. ``crowd`` is the number of other heads' crosses inside
        the selected head's circle.
        """
        if self.trace is not None:
            self.trace.append(
                [
                    round(t_s, 3),
                    None if raw is None else raw.name,
                    round(float(score), 4),
                    None if head_distance_m is None else round(float(head_distance_m), 2),
                    crowd,
                ]
            )
        cfg = self.config
        if raw == SignalState.RED or raw == SignalState.RED_YELLOW:
            self._last_red_t = t_s
        if (
            raw == SignalState.YELLOW
            and self._last_red_t is not None
            and t_s - self._last_red_t < cfg.yellow_after_red_s
        ):
            raw = SignalState.RED
        if raw not in _COLOURS:
            if self._candidate != SignalState.GREEN:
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
        if raw == self._candidate and not (
            raw == SignalState.GREEN and t_s - self._candidate_last_t > cfg.green_max_gap_s
        ):
            self._candidate_n += 1
        else:
            self._candidate, self._candidate_n, self._candidate_t0 = raw, 1, t_s
        self._candidate_last_t = t_s
        near = head_distance_m is None or head_distance_m <= cfg.green_confirm_range_m
        if raw == SignalState.GREEN and self._last_colour != SignalState.GREEN and near:
            confirmed = (
                self._candidate_n >= cfg.confirm_frames and t_s - self._candidate_t0 >= cfg.green_confirm_s - 1e-9
            )
        else:
            confirmed = self.state == SignalState.UNKNOWN or self._candidate_n >= cfg.confirm_frames
        if confirmed:
            self.state = self._last_colour = raw
            self.confidence = 0.0
            self._candidate, self._candidate_n = None, 0
            self._agree(score, t_s)
        return self.state

    def _agree(self, score: float, t_s: float) -> None:
        a = self.config.confidence_alpha
        self.confidence = (1 - a) * self.confidence + a * float(score) if self.confidence else float(score)
        self._last_agree_t = t_s
