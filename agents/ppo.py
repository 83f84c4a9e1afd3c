"""Reference agent: the PPO policy trained by ``agents/train_ppo.py`` (``models/ppo_stop``).

It sees what a policy sees in TrafficLight-v0's ``state`` mode: the planner observation goes
through the env's own observation builder and the policy's feature map
(:mod:`tlsim.envs.policy`). ``policy=DIR`` loads another trained policy folder.
"""

from pathlib import Path

from tlsim.envs.policy import MlpPolicy, PolicyAgent

DEFAULT_POLICY = Path(__file__).resolve().parents[1] / "models" / "ppo_stop"


def make_agent(policy: str = str(DEFAULT_POLICY), **kwargs):
    return PolicyAgent(MlpPolicy(Path(policy)), name="ppo", **kwargs)
