"""The judge: did the ego stop correctly? Scored from ground truth only.

The loop feeds :meth:`Judge.update` one :class:`JudgeSample` per simulation step:
the ego's true front-bumper position, speed and acceleration, its SUMO lane and
route, the true SUMO state string of every traffic light, its leader, and
SUMO's collision report. The judge never sees perception output, so it scores
the *consequences* of the recognizer and the planner, not their outputs.

Terms
-----
*Stop line*: the line across the end of a signalized approach lane
(:attr:`tlsim.hdmap.HDMap.stop_lines`), a segment from ``right`` to ``left``.
*Approach*: all lanes of one edge that end at a junction; one junction pass of
the ego over an approach is one *pass*. Everything below is counted at most once
per pass, so a trajectory that wiggles back and forth over a line counts once.
A pass ends once the ego is more than ``pass_reset_m`` from the approach's stop
lines after crossing them (or after another approach has come ahead instead),
so a route that loops back through the same junction is judged again.

*Movement state*: the true state of the connection the ego takes over a stop
line. The connection is the link from the crossed lane to the route's next edge
after that lane's edge. If the crossed lane has no link to that edge (the ego
crossed the left-turn lane's line on its green arrow and then went straight),
the links from *any* lane of the approach edge to the next route edge are used
(the movement actually made) and the most restrictive state among them counts:
this is how going around a signal by changing lanes is caught. If the route does
not continue through that junction (or the lane's edge is not on the route), the
crossed lane's own links count, most restrictive first. An unsignalized
connection to the next edge has state OFF (nothing to violate). Restrictiveness:
RED > RED_YELLOW > YELLOW > UNKNOWN > OFF > GREEN.

Rules
-----
**Crossing.** The front bumper crosses a stop line when the straight segment
between two consecutive samples goes from on-or-before the line (signed distance
along the line's heading <= 0) to after it (> 0) and meets the line segment,
extended on each side by ``lateral_margin_m`` (about half a car width, so a car
whose body still overlaps the line counts). Every stop line of the map is tested,
not only the lane the ego reports, so changing lanes cannot hide a crossing. A
crossing needs a previous sample before the line: spawning past a line is no
crossing; so is a jump longer than ``max_jump_m`` between two samples (a
teleport, not driving). The movement state is read at both samples around the
crossing and the less restrictive one is used: the crossing happened somewhere
in between, and the ego gets the benefit of the doubt at one step's resolution.
Each crossing records exactly one event: ``red_violation``, ``amber_violation``
or ``crossed`` (a legal crossing, for the record).

**Red-light violation** (``red_violation``): a crossing while the movement state
is RED or RED_YELLOW. A light that turns red after the ego crossed is no
violation (the crossing was judged when it happened, and is never judged again
in that pass).

**Amber violation** (``amber_violation``): a crossing on YELLOW when the ego could
have stopped at yellow onset. While an approach is ahead, the judge remembers the
ego's distance ``d`` to its stop line and speed ``v`` at the step its movement
state turned YELLOW; the crossing is a violation if ``d > v*t_r + v^2/(2*b)``
(:func:`tlsim.ego.idm.can_stop`, ``t_r = t_reaction_s``, ``b = b_comf_mps2``).
Crossing on yellow inside the dilemma zone (``d`` at or below that bound) is a
legal crossing. If the light was already yellow when the approach first came
ahead, that first observation stands in for the onset: the true onset was
farther away, so this can only excuse, never convict, a driver at steady speed.
If no yellow was observed at all before the crossing, it is a legal crossing
marked "yellow onset not observed".

**Stopped correctly** (``stopped_correctly``): while the movement state of the
approach ahead (found with :meth:`HDMap.next_stop` from the ego's lane and
position, :func:`tlsim.hdmap.lane_position`) is RED or RED_YELLOW, the speed is
below ``stop_speed_mps`` and either the bumper is 0 to ``stop_window_m`` before
the line, or the ego is queued: a leader within ``queue_gap_m`` that is itself
below ``queue_leader_speed_mps`` (an unknown leader speed counts as stopped),
no farther than ``queue_range_m`` from the line. Counted once per pass, the first
step the condition holds, and only before the pass's crossing.

**False stop** (``false_stop``): speed below ``false_stop_speed_mps`` within
``false_stop_range_m`` before a stop line whose movement state is GREEN, with no
leader within ``false_stop_leader_m``. The state must have been green for at
least ``false_stop_grace_s`` as observed, so pulling away after red turns green
(reaction time plus getting up to speed) is not a false stop. Once per pass.

**Hard braking** (``hard_brake``): longitudinal acceleration below
``-hard_brake_mps2``. One event per braking episode: the episode ends when the
acceleration rises above ``-(hard_brake_mps2 - hard_brake_hysteresis_mps2)``.

**Collision** (``collision``): SUMO reported a collision involving the ego, or
(with ``leader_overlap_is_collision``) the bumper-to-bumper gap to the leader is
negative, i.e. the footprints overlap. One event per episode of contact.

**Route completion**: ``route_progress_m / route_length_m`` of the latest sample,
clipped to 0..1.

**Score** (in the style of the CARLA leaderboard's driving score)::

    score = completion * red_penalty**red * amber_penalty**amber
            * collision_penalty**collisions * false_stop_penalty**false_stops

with 0.7, 0.85, 0.6 and 0.95 by default. Hard brakes are reported, not scored.

Events carry the time and position of what happened: for a crossing, the point
on the bumper's path where it met the line and the interpolated time; otherwise
the sample's.
"""

from tlsim.judge.rules import Judge
from tlsim.judge.schema import Event, EventKind, JudgeConfig, JudgeError, JudgeSample

__all__ = ["Event", "EventKind", "Judge", "JudgeConfig", "JudgeError", "JudgeSample"]
