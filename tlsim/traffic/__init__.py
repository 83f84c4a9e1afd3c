"""SUMO traffic: the libsumo session (the only libsumo importer) and the data it reads."""

from tlsim.traffic.session import DEFAULT_STEP_LENGTH_S, EGO_ID, SessionConfig, TrafficSession
from tlsim.traffic.types import NextSignal, VehicleState

__all__ = ["DEFAULT_STEP_LENGTH_S", "EGO_ID", "NextSignal", "SessionConfig", "TrafficSession", "VehicleState"]
