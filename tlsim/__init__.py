"""tlsim: closed-loop traffic-light simulator (SUMO traffic, pybullet camera, ViTLR, HD-map selector).

Importing tlsim registers the gymnasium environment ``tlsim/TrafficLight-v0`` and does nothing else
(the environment's module is imported only when it is made).
"""


def _register() -> None:
    try:
        import gymnasium  # lazy: local to the registration so the package namespace stays empty (runs at import)
    except ImportError:  # pragma: no cover - gymnasium is a dependency
        return
    if "tlsim/TrafficLight-v0" not in gymnasium.registry:
        gymnasium.register(id="tlsim/TrafficLight-v0", entry_point="tlsim.envs.traffic_light:TrafficLightEnv")


_register()
