"""Powertrain: electric machines (envelope, loss maps, fits, idle losses), transmission,
friction brakes, battery + inverter, and the compiled drive tables the simulation uses.

Public API
----------
- :class:`ElectricMachine` (machine at its shaft) and :class:`DriveUnit` (e-axle at the wheel),
  vectorised over numpy arrays.
- :func:`build_drive_tables` -> :class:`DriveTables`; compiled lookups
  :func:`drive_coefficients`, :func:`machine_loss_w`, :func:`axle_power_flow`, ...
- Loss maps: :class:`LossMap`, :func:`read_csv_map`, :func:`read_vmap`, :func:`load_loss_map`.
- Pure functions: transmission (:func:`motor_torque_nm`, :func:`wheel_force_n`,
  :func:`transmission_loss_w`), brakes (:func:`brake_heat_w`, :func:`brake_force_step`, ...),
  battery (:func:`battery_power_w`, :func:`conversion_loss_w`, :func:`battery_step`).
"""

from .analytic import analytic_loss_w, normalised_loss
from .battery import battery_power_w, battery_step, conversion_loss_w, soc_step
from .brakes import (
    BRAKE_TIME_CONSTANT_S,
    brake_force_command_n,
    brake_force_step,
    brake_heat_w,
    brake_torque_nm,
)
from .drive import DriveUnit, drive_fit, force_limits_n
from .envelope import first_order_step, is_overspeed, reflected_inertia_kgm2, torque_limits_nm
from .fit import quadratic_fit
from .lookup import bilinear, loss_off_kernel, loss_on_kernel
from .machine import ElectricMachine, load_loss_map, machine_params
from .maps import LossMap, analytic_grid, read_csv_map, read_vmap
from .tables import (
    STATE_DECLUTCHED,
    STATE_OFF,
    STATE_ON,
    DriveTables,
    axle_motor_speed_radps,
    axle_motor_torque_nm,
    axle_overspeed_flag,
    axle_power_flow,
    axle_transmission_loss_w,
    axle_wheel_force_n,
    build_drive_tables,
    drive_coefficients,
    drive_overspeed,
    machine_loss_off_w,
    machine_loss_w,
    machine_torque_limits_nm,
    machine_torque_step,
)
from .transmission import motor_speed_radps, motor_torque_nm, transmission_loss_w, wheel_force_n

__all__ = [
    "BRAKE_TIME_CONSTANT_S",
    "STATE_DECLUTCHED",
    "STATE_OFF",
    "STATE_ON",
    "DriveTables",
    "DriveUnit",
    "ElectricMachine",
    "LossMap",
    "analytic_grid",
    "analytic_loss_w",
    "axle_motor_speed_radps",
    "axle_motor_torque_nm",
    "axle_overspeed_flag",
    "axle_power_flow",
    "axle_transmission_loss_w",
    "axle_wheel_force_n",
    "battery_power_w",
    "battery_step",
    "bilinear",
    "brake_force_command_n",
    "brake_force_step",
    "brake_heat_w",
    "brake_torque_nm",
    "build_drive_tables",
    "conversion_loss_w",
    "drive_coefficients",
    "drive_fit",
    "drive_overspeed",
    "first_order_step",
    "force_limits_n",
    "is_overspeed",
    "load_loss_map",
    "loss_off_kernel",
    "loss_on_kernel",
    "machine_loss_off_w",
    "machine_loss_w",
    "machine_params",
    "machine_torque_limits_nm",
    "machine_torque_step",
    "motor_speed_radps",
    "motor_torque_nm",
    "normalised_loss",
    "quadratic_fit",
    "read_csv_map",
    "read_vmap",
    "reflected_inertia_kgm2",
    "soc_step",
    "torque_limits_nm",
    "transmission_loss_w",
    "wheel_force_n",
]
