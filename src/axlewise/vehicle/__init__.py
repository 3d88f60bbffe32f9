"""Vehicle plant: multi-axle yaw-roll truck with wheel spin and Magic Formula tyres.

Python side: :func:`build_plant_params` (specs -> arrays), :func:`initial_state`,
:func:`mechanical_energy`, :func:`read_tir`; compiled: :func:`plant_step`. Index constants of
the state, input and output arrays are in :mod:`axlewise.vehicle.layout`.
"""

from . import layout
from .params import PlantParams, build_plant_params
from .plant import (
    axle_loads,
    energy_balance_residual,
    initial_state,
    mechanical_energy,
    mechanical_energy_njit,
    plant_step,
    run_fixed_inputs,
    run_input_table,
)
from .tir import parse_tir, read_tir
from .tyre import cornering_stiffness, mf_forces, pack_mf, slip_stiffness

__all__ = [
    "PlantParams",
    "axle_loads",
    "build_plant_params",
    "cornering_stiffness",
    "energy_balance_residual",
    "initial_state",
    "layout",
    "mechanical_energy",
    "mechanical_energy_njit",
    "mf_forces",
    "pack_mf",
    "parse_tir",
    "plant_step",
    "read_tir",
    "run_fixed_inputs",
    "run_input_table",
    "slip_stiffness",
]
