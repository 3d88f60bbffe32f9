"""Tyre-model registry: every tyre model behind one kernel contract.

A tyre model is one module of this package with

* ``PARAMS``: its pydantic parameter spec (the ``[params]`` table of a tyre TOML with
  ``model = "<name>"``), or ``None`` for PAC2002, whose coefficients are ``TyreSpec.mf``;
* ``WIDTH`` and ``pack(tyre) -> float64[WIDTH]``: its parameters as one float row;
* compiled (``@njit(cache=True, error_model="numpy", inline="always")``) kernel functions on the
  packed 2-D array ``rows`` (one row per axle):
  ``forces(rows, row, fz_n, kappa, alpha_rad, mu_scale) -> (fx_n, fy_n, dfx_dkappa_n)``,
  ``peak_x(rows, row, fz_n, mu_scale, side) -> (peak_n, kappa_peak)`` (``side`` +1 traction,
  -1 braking), ``peak_x_asymmetric(rows, row) -> bool`` (whether the braking peak differs)
  and ``slip_stiffness_at(rows, row, fz_n)`` [N] (the creep-aware allocation's K_x);
* ``cornering_stiffness(row, fz_n)`` [N/rad] and ``slip_stiffness(row, fz_n)`` [N] at zero slip
  on one 1-D packed row (the reference model).

:data:`MODELS` registers each model with its name (``TyreSpec.model``) and its integer id. The
packed row of every axle is :data:`ROW_WIDTH` wide; the model's columns come first, the id is
in column :data:`C_MODEL`. The compiled kernel dispatches on that integer in
:mod:`._dispatch` (``tyre_forces``, ``tyre_peak_x``, ``tyre_peak_x_asymmetric``,
``tyre_slip_stiffness``), a file
**generated from** :data:`MODELS` (``python -m axlewise.vehicle.tyres``; a test fails when it is
out of date). numba cannot cache a function passed as an argument, so the dispatch is an
``if``/``elif`` on the id inside one cached function: the registry is for models inside
axlewise (CONTRIBUTING.md "Add a tyre model").
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import NamedTuple

import numpy as np

from ...errors import InputError
from . import brush, pac2002


class TyreModel(NamedTuple):
    """One registered tyre model."""

    name: str
    id: int
    module: ModuleType


#: the registered models: name (``TyreSpec.model``), integer id (the kernel's dispatch), module.
#: Adding a model = its module + one line here (then ``python -m axlewise.vehicle.tyres``).
MODELS: tuple[TyreModel, ...] = (
    TyreModel("pac2002", 0, pac2002),
    TyreModel("brush", 1, brush),
)

#: width of every packed tyre row; the model id is its last column
ROW_WIDTH = 64
C_MODEL = ROW_WIDTH - 1

#: what a model module must define (checked at import and by tests/unit/vehicle/test_tyre_models.py)
CONTRACT = (
    "PARAMS",
    "WIDTH",
    "pack",
    "forces",
    "peak_x",
    "peak_x_asymmetric",
    "slip_stiffness_at",
    "cornering_stiffness",
    "slip_stiffness",
)
#: the compiled contract functions the generated dispatch calls, with their arguments
KERNEL_FUNCTIONS = {
    "forces": ("tyre_forces", "rows, row, fz_n, kappa, alpha_rad, mu_scale", "0.0, 0.0, 0.0"),
    "peak_x": ("tyre_peak_x", "rows, row, fz_n, mu_scale, side", "0.0, 0.1"),
    "peak_x_asymmetric": ("tyre_peak_x_asymmetric", "rows, row", "False"),
    "slip_stiffness_at": ("tyre_slip_stiffness", "rows, row, fz_n", "0.0"),
}


def _check_registry() -> None:
    names = [m.name for m in MODELS]
    ids = [m.id for m in MODELS]
    if len(set(names)) != len(names) or sorted(ids) != list(range(len(ids))):
        raise RuntimeError(f"tyre models need unique names and ids 0..n-1: {names} {ids}")
    for m in MODELS:
        missing = [a for a in CONTRACT if not hasattr(m.module, a)]
        if missing:
            raise RuntimeError(f"tyre model {m.name!r} lacks {', '.join(missing)}")
        if not 0 < m.module.WIDTH <= C_MODEL:
            raise RuntimeError(f"tyre model {m.name!r}: WIDTH must be in 1..{C_MODEL}")


_check_registry()
BY_NAME = {m.name: m for m in MODELS}
BY_ID = {m.id: m for m in MODELS}


def model_names() -> list[str]:
    """Names of the registered tyre models."""
    return list(BY_NAME)


def get_model(name: str) -> TyreModel:
    """The tyre model registered as ``name`` (InputError listing the valid names)."""
    try:
        return BY_NAME[name]
    except KeyError:
        raise InputError(
            f"unknown tyre model; valid names: {', '.join(BY_NAME)}", location="model", value=name
        ) from None


def pack_tyre(tyre) -> np.ndarray:
    """The packed row of a tyre (:data:`ROW_WIDTH` floats, the model id in :data:`C_MODEL`)."""
    m = get_model(tyre.model)
    own = np.asarray(m.module.pack(tyre), dtype=np.float64)
    if own.shape != (m.module.WIDTH,):
        raise RuntimeError(f"tyre model {m.name!r} packed {own.shape}, not ({m.module.WIDTH},)")
    row = np.zeros(ROW_WIDTH)
    row[: own.size] = own
    row[C_MODEL] = m.id
    return row


def _model_of_row(row: np.ndarray) -> ModuleType:
    return BY_ID[int(row[C_MODEL])].module


def cornering_stiffness(row: np.ndarray, fz_n: float) -> float:
    """Cornering stiffness at zero slip of one tyre (packed row, any model) [N/rad], positive."""
    return float(_model_of_row(row).cornering_stiffness(row, fz_n))


def slip_stiffness(row: np.ndarray, fz_n: float) -> float:
    """Longitudinal slip stiffness at zero slip of one tyre (packed row, any model) [N]."""
    return float(_model_of_row(row).slip_stiffness(row, fz_n))


DISPATCH_FILE = Path(__file__).with_name("_dispatch.py")


def generate_dispatch() -> str:
    """Source of :mod:`._dispatch`: one ``if`` per registered model and kernel function."""
    out = [
        '"""Integer dispatch of the tyre models in compiled code.',
        "",
        "GENERATED from axlewise.vehicle.tyres.MODELS by `python -m axlewise.vehicle.tyres`;",
        "do not edit (tests/unit/vehicle/test_tyre_models.py checks it is current).",
        '"""',
        "",
        "from __future__ import annotations",
        "",
        "from numba import njit",
        "",
    ]
    imports = {m.module.__name__.rsplit(".", 1)[1]: m.id for m in MODELS}
    out += [f"from . import {mod} as _m{imports[mod]}" for mod in sorted(imports)]
    out += ["", f"C_MODEL = {C_MODEL}  # column of the model id in a packed row"]
    for fn, (name, args, default) in KERNEL_FUNCTIONS.items():
        out += [
            "",
            "",
            '@njit(cache=True, error_model="numpy", inline="always")',
            f"def {name}({args}):",
            f'    """``{fn}`` of the tyre model whose id is in ``rows[row, C_MODEL]``."""',
            "    model = rows[row, C_MODEL]",
        ]
        for m in MODELS:
            out += [f"    if model == {float(m.id)!r}:", f"        return _m{m.id}.{fn}({args})"]
        out.append(f"    return {default}")
    return "\n".join(out) + "\n"


def write_dispatch() -> bool:
    """Regenerate :mod:`._dispatch`; True if the file changed."""
    text = generate_dispatch()
    if DISPATCH_FILE.exists() and DISPATCH_FILE.read_text() == text:
        return False
    DISPATCH_FILE.write_text(text)
    return True


try:
    from ._dispatch import (  # noqa: E402  (generated from MODELS above)
        tyre_forces,
        tyre_peak_x,
        tyre_peak_x_asymmetric,
        tyre_slip_stiffness,
    )
except ImportError:  # out of date (a contract function added): regenerate it, the only way on
    import warnings

    _STALE = f"{DISPATCH_FILE} is out of date: run `python -m axlewise.vehicle.tyres`"
    warnings.warn(_STALE, RuntimeWarning, stacklevel=2)

    def _stale(*args):
        raise RuntimeError(_STALE)

    tyre_forces = tyre_peak_x = tyre_peak_x_asymmetric = tyre_slip_stiffness = _stale

__all__ = [
    "C_MODEL",
    "MODELS",
    "ROW_WIDTH",
    "TyreModel",
    "cornering_stiffness",
    "generate_dispatch",
    "get_model",
    "model_names",
    "pack_tyre",
    "slip_stiffness",
    "tyre_forces",
    "tyre_peak_x",
    "tyre_peak_x_asymmetric",
    "tyre_slip_stiffness",
]
