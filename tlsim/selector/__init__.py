"""The HD-map ego-lane selector (paper, Fig. 2): which detection is the ego lane's signal."""

from tlsim.selector.arbiter import ArbiterConfig, TemporalArbiter
from tlsim.selector.ego_lane import EgoLaneSelector, SelectorConfig, SelectorOutput
from tlsim.selector.stats import SelectorStats

__all__ = ["ArbiterConfig", "EgoLaneSelector", "SelectorConfig", "SelectorOutput", "SelectorStats", "TemporalArbiter"]
