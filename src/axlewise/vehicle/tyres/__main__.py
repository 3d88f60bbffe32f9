"""``python -m axlewise.vehicle.tyres``: regenerate the kernel's tyre-model dispatch."""

from . import DISPATCH_FILE, write_dispatch

print(f"{DISPATCH_FILE}: {'written' if write_dispatch() else 'up to date'}")
