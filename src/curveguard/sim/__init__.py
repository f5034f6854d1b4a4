"""The simulated world: procedural roads (and, later, camera rigs and rides)."""
