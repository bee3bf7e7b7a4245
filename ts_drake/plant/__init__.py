"""The robot: kinematic unicycle plant and its geometry for rendering and replay."""
