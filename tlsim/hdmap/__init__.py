"""HD map built from any SUMO network: lanes, stop lines, signal groups and heads, and queries."""

from tlsim.hdmap.map import HDMap, lane_position
from tlsim.hdmap.model import Junction, Lane, Link, NextStop, SignalGroup, SignalHead, StopLine

__all__ = ["HDMap", "Junction", "Lane", "Link", "NextStop", "SignalGroup", "SignalHead", "StopLine", "lane_position"]
