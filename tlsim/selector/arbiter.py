"""Temporal arbitration of the per-frame ego-lane state, aware of the signal's program.

Each frame's raw selection (a colour, or nothing) and its calibrated confidence ``p`` (the
detection's score: a probability when the model has a calibration, see
:mod:`tlsim.vitlr.calibration`) go in; a stable state comes out. The rules, in order:

1. **Hold through gaps:** a frame with no selection, OFF or UNKNOWN keeps the last colour for up
   to ``hold_timeout_s`` after a frame last agreed with it; after that the output is UNKNOWN
   (LED flicker, occlusion and missed detections are short; a real outage is not). With
   ``yellow_lead_s`` set, a YELLOW is not held past its programmed end: once it has been shown
   for the group's yellow time (``SignalGroup.yellow_s``) less ``yellow_lead_s``, a gap turns it
   RED, the program's next state (the recognizer can read the lamp change itself as OFF for half
   a second, and a YELLOW held over it is a go shown at a red). Earlier in the yellow a gap still
   holds it: a RED shown seconds early would ask a car that decided to go for a stop.
2. **Evidence for a change:** a colour other than the output's is a *candidate*. Each frame that
   reads it adds its ``p`` to the candidate's evidence [confident frames]; a frame that reads the
   output's colour or a third colour ends the candidate, and so does a gap of more than
   ``max_gap_s`` without it. The output switches when the evidence reaches the change's need:

   ====================================  ==================================================
   change (from the last colour output)  evidence needed [confident frames]
   ====================================  ==================================================
   towards stopping (GREEN -> YELLOW,    ``stop_frames``, legal or not (erring towards
   anything -> RED or RED_YELLOW)        stopping is safe); the first RED or RED_YELLOW of
                                         a group needs one frame, a first YELLOW
                                         ``stop_frames``
   towards going, legal in the program   ``go_frames x distance factor x crowd factor``
   (RED -> GREEN, RED_YELLOW -> GREEN),
   or a first GREEN
   towards going, not in the program     ``illegal_frames x distance factor x crowd factor``
   (RED -> YELLOW where it never happens)
   ====================================  ==================================================

   with ``distance factor = 1 + max(0, d - near_m) / distance_scale_m`` for the governing head
   at ``d`` [m] (unknown: ``near_m``) and ``crowd factor = 1 + crowd_weight x n``, ``n`` the
   other heads' crosses within half the taken head's radius (see ``EgoLaneSelector._match``),
   counted beyond ``near_m`` (nearer, neighbouring heads are resolved in the image). So
   a GREEN needs confirmation at every distance, more the farther and the more crowded the head,
   less the more confident the reads. With the defaults and reads at ``p = 0.95`` (15 Hz), a
   GREEN alone within 30 m is confirmed 0.53 s after its first read (so a 0.5 s blip is not), at
   80 m after 1.2 s.
   An illegal change (YELLOW after RED where the program never does it) holds the previous
   state until the evidence is overwhelming.
3. **The program:** the legal changes are the governing signal group's ``transitions`` from the
   HD map (:class:`~tlsim.hdmap.model.SignalGroup`). Where the map has none, the national default
   :data:`DEFAULT_TRANSITIONS` applies (:data:`DEFAULT_TRANSITION_SET`: the Vienna Convention's
   sequence as Germany, the UK and most of Europe run it, with and without RED_YELLOW, which also
   holds every US/Canada program). A change of governing group (the next junction) starts afresh.
   A YELLOW output for longer than the group's yellow time (``yellow_s``) is judged as the RED
   the program has moved on to: a GREEN after it is the legal RED -> GREEN, not the illegal
   YELLOW -> GREEN (a far misread YELLOW, timed out to UNKNOWN, otherwise kept a true GREEN
   unconfirmed until 3 m before the line: the released-stack search's trial 8).

Why: a wrong GREEN is the misread that makes a stopping car go (a 0.5 s GREEN blip on a red arrow
3 m before the line made a car run a red; three GREEN blips at 80-40 m made one accelerate), and
a YELLOW after RED made a car standing at the line decide it could not stop. A late true GREEN
costs under a second of waiting. The defaults are picked from the false-go / green-start-delay
curve in the README.

Confidence is an exponential average of the ``p`` of frames that agree with the output, and age
is the time since a frame last agreed with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from tlsim.signals import SignalState

S = SignalState
_COLOURS = (S.RED, S.YELLOW, S.RED_YELLOW, S.GREEN)
#: How much a state restricts: a change to an equal or higher rank is towards stopping.
_RANK = {S.GREEN: 0, S.YELLOW: 1, S.RED: 2, S.RED_YELLOW: 2}

#: Name of the transition set used where the map has no program.
DEFAULT_TRANSITION_SET = "vienna-convention (RED -> [RED_YELLOW ->] GREEN -> YELLOW -> RED)"
#: Legal changes where the map has no program (see the module docstring).
DEFAULT_TRANSITIONS = frozenset(
    {(S.RED, S.GREEN), (S.RED, S.RED_YELLOW), (S.RED_YELLOW, S.GREEN), (S.GREEN, S.YELLOW), (S.YELLOW, S.RED)}
)


@dataclass(frozen=True)
class ArbiterConfig:
    """Settings of the arbitration rules (see the module docstring).

    Attributes:
        hold_timeout_s: a colour is held this long without an agreeing frame [s].
        max_gap_s: a candidate survives frames without it for this long [s].
        stop_frames: evidence for a legal change towards stopping [confident frames].
        go_frames: evidence for a legal change into GREEN, near and alone [confident frames].
        illegal_frames: evidence for a change the program never makes [confident frames].
        near_m: the distance within which the need does not grow [m].
        distance_scale_m: beyond ``near_m``, the need grows by its base every this many metres [m].
        crowd_weight: the need grows by this fraction of its base per crowding head.
        confidence_alpha: weight of the newest frame in the confidence average.
        yellow_lead_s: how long before its programmed end a YELLOW held through a gap turns RED
            [s] (rule 1; less than the planner's ``yellow_lag_s``, 0.4 s, so that a car that
            decided to go has crossed before a RED is shown); ``None``: held like any colour.
    """

    hold_timeout_s: float = 2.0
    max_gap_s: float = 0.5
    stop_frames: float = 1.5
    go_frames: float = 8.0
    illegal_frames: float = 90.0
    near_m: float = 30.0
    distance_scale_m: float = 40.0
    crowd_weight: float = 0.5
    confidence_alpha: float = 0.5
    yellow_lead_s: Optional[float] = 0.3


class TemporalArbiter:
    """Turns per-frame raw states into a stable ego-lane state."""

    def __init__(self, config: ArbiterConfig = ArbiterConfig()) -> None:
        self.config = config
        #: When a list, every update's inputs are appended to it: ``[t_s, raw, score, distance,
        #: crowd, group]`` (for :mod:`tlsim.selector.replay`).
        self.trace: Optional[list] = None
        self.reset()

    def reset(self) -> None:
        self.state = S.UNKNOWN
        self.confidence = 0.0
        self._last_agree_t: Optional[float] = None
        self._last_colour: Optional[SignalState] = None
        self._group: Optional[str] = None
        self._shown_since = 0.0  # when the output last changed colour [s]
        self._drop_candidate()

    def _drop_candidate(self) -> None:
        self._candidate: Optional[SignalState] = None
        self._evidence = 0.0
        self._candidate_last_t = 0.0

    def age_s(self, t_s: float) -> float:
        """Seconds since a frame last agreed with the output (inf if never)."""
        return float("inf") if self._last_agree_t is None else t_s - self._last_agree_t

    def need(
        self,
        target: SignalState,
        head_distance_m: Optional[float],
        crowd: int,
        transitions,
        t_s: Optional[float] = None,
        yellow_s: Optional[float] = None,
    ) -> float:
        """Evidence [confident frames] a change from the last colour to ``target`` needs (rule 2).

        ``t_s`` [s] and ``yellow_s`` [s], where given, let a YELLOW past its programmed time count
        as the RED that follows it (rule 3).
        """
        cfg = self.config
        prev = self._reference(t_s, transitions, yellow_s)
        if prev is None and target in (S.RED, S.RED_YELLOW):
            return 0.0
        if prev == target:  # the same colour again after a gap that timed out (a truck hid the head)
            return cfg.stop_frames
        if target != S.GREEN and (prev is None or _RANK[target] >= _RANK[prev]):
            return cfg.stop_frames
        legal = prev is None or (prev, target) in (transitions or DEFAULT_TRANSITIONS)
        d = cfg.near_m if head_distance_m is None else head_distance_m
        # Within near_m neighbouring heads are resolved (>= 15 px apart, boxes >= 10 px wide): no
        # false go taken from a neighbour's detection happened nearer than 42 m in the sweep.
        crowding = crowd if d > cfg.near_m else 0
        factor = (1.0 + max(0.0, d - cfg.near_m) / cfg.distance_scale_m) * (1.0 + cfg.crowd_weight * crowding)
        return (cfg.go_frames if legal else cfg.illegal_frames) * factor

    def update(
        self,
        raw: Optional[SignalState],
        score: float,
        t_s: float,
        head_distance_m: Optional[float] = None,
        crowd: int = 0,
        transitions: Optional[frozenset] = None,
        group: Optional[str] = None,
        yellow_s: Optional[float] = None,
    ) -> SignalState:
        """Feed one frame; returns the arbitrated state.

        Args:
            raw: this frame's selected state (``None``: nothing selected).
            score: its calibrated confidence in [0, 1].
            t_s: the frame's capture time [s].
            head_distance_m: depth of the nearest governing head [m] (``None``: unknown, e.g. out
                of view close to the line).
            crowd: other heads' crosses within half the taken head's radius.
            transitions: the governing group's legal ``(from, to)`` changes (``None`` or empty:
                :data:`DEFAULT_TRANSITIONS`).
            group: the governing group's id; a change starts afresh.
            yellow_s: the governing group's programmed yellow time [s] (rule 1), if known.
        """
        if self.trace is not None:
            self.trace.append(
                [
                    round(t_s, 3),
                    None if raw is None else raw.name,
                    round(float(score), 4),
                    None if head_distance_m is None else round(float(head_distance_m), 2),
                    crowd,
                    group,
                ]
            )
        cfg = self.config
        if group != self._group:
            self.reset()
            self._group = group
        if raw not in _COLOURS:
            if self._candidate is not None and t_s - self._candidate_last_t > cfg.max_gap_s:
                self._drop_candidate()
            if self.state in _COLOURS and self.age_s(t_s) > cfg.hold_timeout_s:
                self.state, self.confidence = S.UNKNOWN, 0.0
            elif self._yellow_ran_out(t_s, transitions, yellow_s):
                self.state = self._last_colour = S.RED
                self._shown_since = t_s
                self._drop_candidate()
            elif self.state in _COLOURS:
                self.confidence *= 0.9
            return self.state
        if raw == self.state:
            self._drop_candidate()
            self._agree(score, t_s)
            return self.state
        if raw != self._candidate or t_s - self._candidate_last_t > cfg.max_gap_s:
            self._drop_candidate()
            self._candidate = raw
        self._evidence += float(score)
        self._candidate_last_t = t_s
        if self._evidence >= self.need(raw, head_distance_m, crowd, transitions, t_s, yellow_s) - 1e-9:
            self.state = self._last_colour = raw
            self._shown_since = t_s
            self.confidence = 0.0
            self._drop_candidate()
            self._agree(score, t_s)
        return self.state

    def _reference(self, t_s: Optional[float], transitions, yellow_s: Optional[float]) -> Optional[SignalState]:
        """The colour a change is judged from: the last one, or RED for a YELLOW past its time."""
        prev = self._last_colour
        if prev != S.YELLOW or t_s is None or yellow_s is None or t_s - self._shown_since < yellow_s:
            return prev
        return S.RED if (S.YELLOW, S.RED) in (transitions or DEFAULT_TRANSITIONS) else prev

    def _yellow_ran_out(self, t_s: float, transitions, yellow_s: Optional[float]) -> bool:
        """Rule 1's YELLOW: shown for its programmed time less the lead, where RED follows it."""
        lead = self.config.yellow_lead_s
        if lead is None or yellow_s is None or self.state != S.YELLOW:
            return False
        if t_s - self._shown_since < yellow_s - lead:
            return False
        return (S.YELLOW, S.RED) in (transitions or DEFAULT_TRANSITIONS)

    def _agree(self, score: float, t_s: float) -> None:
        a = self.config.confidence_alpha
        self.confidence = (1 - a) * self.confidence + a * float(score) if self.confidence else float(score)
        self._last_agree_t = t_s
