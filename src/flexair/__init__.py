"""flexair: morphing multirotor aerial robots with thruster-integrated flexible continuum links."""

__version__ = "0.1.0"
