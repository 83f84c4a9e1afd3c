"""Scenes as data: ``scene.yaml`` schema, loading by name or path, building with netconvert."""

from tlsim.scenes.loader import Scene, available_scenes, load_scene, scenes_dir

__all__ = ["Scene", "available_scenes", "load_scene", "scenes_dir"]
