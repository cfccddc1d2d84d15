"""radsim: scenario simulator and CAN replay tools for radreg."""

__version__ = "0.1.0"
