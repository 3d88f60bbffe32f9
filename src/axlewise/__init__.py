"""axlewise: wheel-torque coordination for heavy battery-electric trucks with several e-axles."""

from .errors import InputError
from .specs import load_machine, load_tyre, load_vehicle

__version__ = "0.1.0"


def load_route(name_or_path, **kwargs):
    """Load a built-in route by name or a route file (CSV, .vdri, .gpx, .toml); see ``axlewise.road``."""
    from .road import load_route as _load

    return _load(name_or_path, **kwargs)


__all__ = ["InputError", "__version__", "load_machine", "load_route", "load_tyre", "load_vehicle"]
