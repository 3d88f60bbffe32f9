"""The simulation loop: specs -> compiled arrays, the compiled closed loop, the recorder."""

from .run import STOP_NAMES, simulate

__all__ = ["STOP_NAMES", "simulate"]
