"""Planning: the agent interface, agent loading by path, and the reference stop-line planner."""

from tlsim.planning.interface import Agent, Observation, load_agent

__all__ = ["Agent", "Observation", "load_agent"]
