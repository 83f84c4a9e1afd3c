"""What an episode leaves in memory: one :class:`StepRecord` per step, and the :class:`EpisodeResult`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from tlsim.render.renderer import Frame
from tlsim.selector import SelectorOutput
from tlsim.signals import SignalState


@dataclass
class StepRecord:
    """What one step produced (for reports, video and profile plots)."""

    t_s: float
    x_m: float
    y_m: float
    yaw_rad: float
    speed_mps: float
    accel_mps2: float
    stop_distance_m: Optional[float]
    true_state: Optional[SignalState]
    selected: SelectorOutput
    frame: Optional[Frame] = None
    vehicles: Optional[list] = None
    tls_states: Optional[dict] = None
    detections: list = field(default_factory=list)
    events: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    #: The localization estimate's error this step: longitudinal [m], lateral [m], yaw [rad], pitch [rad].
    loc_error: Optional[np.ndarray] = None
    #: With a camera rig: the camera read this step (``frame`` is its frame) and every camera's frame.
    camera: Optional[str] = None
    views: Optional[dict] = None


@dataclass
class EpisodeResult:
    scene: str
    seed: int
    agent: str
    perception: str
    summary: dict
    selector: dict
    sim_s: float
    wall_s: float
    records: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)
