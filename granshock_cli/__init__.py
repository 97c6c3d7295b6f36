"""granshock: piston-driven shock waves in jammed granular packings."""

__version__ = "0.1.0"
