"""The simulated building: its floor plan, procedural textures and mesh writer."""
