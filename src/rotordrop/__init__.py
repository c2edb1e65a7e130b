"""rotordrop: rotor drops onto touchdown bearings in active-magnetic-bearing machines."""

__version__ = "0.1.0"
