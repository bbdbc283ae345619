"""MILAbot host tools: plan lattice builds from meshes and drive the robots that build them."""

__version__ = "0.1.0"
