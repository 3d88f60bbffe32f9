"""The simulation loop: specs -> compiled arrays, the compiled closed loop, the recorder."""

from .run import STOP_NAMES, compile_kernel, simulate

__all__ = ["STOP_NAMES", "compile_kernel", "simulate"]
