"""Metrics: pure functions of a :class:`~axlewise.results.SimulationResult`.

Energies per loss category and the normalised energy (study eq 6.1), lateral margins and
indices (eq 5.1-5.26), time-weighted statistics (§5.2.1), switching (§5.4), energy balance.
"""

from __future__ import annotations

import numpy as np

from . import registry as _registry
from .energy import (
    LOSS_CATEGORIES,
    STUDY_NORMALISED_CATEGORIES,
    energies_kwh,
    energy_accounting,
    energy_balance,
    final_energy_j,
    gained,
    normalised_energy,
)
from .onroad import (
    friction_circle_instant_m,
    friction_circle_instant_of,
    max_tyre_utilisation,
    on_road_mask,
    turnaround_window_m,
    tyre_utilisation,
)
from .slip import slip_energy_shares, wheel_slip_figures
from .stability import (
    axle_groups,
    axle_index,
    axle_margin_n,
    min_axle_index,
    study_index,
    tandem_index,
    wheel_lateral_limit_n,
    wheel_margins_n,
)
from .statistics import (
    hold_weights,
    time_weighted_average,
    time_weighted_percentile,
    time_weighted_percentile_curve,
)
from .switching import switch_count, switch_counts


def road_mu(result) -> float | np.ndarray:
    """The friction the indices are taken against: the recorded ``mu`` column when the route has
    friction segments (``metadata['mu_along_road']``), else the run's ``mu``."""
    if result.metadata.get("mu_along_road") and "mu" in result.table.columns:
        return result.table["mu"].to_numpy(dtype=np.float64)
    return float(result.metadata["mu"])


def axle_indices(result) -> list[np.ndarray]:
    """Index of every axle over the run (eq 5.11/5.12, 5.23-5.25), front to rear."""
    t = result.table
    mu = road_mu(result)
    out = []
    for i in range(1, result.n_axles + 1):
        cols = [
            [t[f"wheel{i}{side}_{q}_n"].to_numpy(dtype=np.float64) for side in "LR"]
            for q in ("fz", "fx", "fy")
        ]
        out.append(axle_index(mu, *cols))
    return out


def load_groups(result) -> list[list[int]]:
    """The run's axles (0-based) per load group (:func:`~.stability.axle_groups`).

    From the ``load_group`` of each axle in ``metadata['vehicle_spec']`` (recorded by
    :func:`axlewise.simulate`); a result without it (hand-made) has every axle on its own.
    """
    axles = (result.metadata.get("vehicle_spec") or {}).get("axles") or []
    n = result.n_axles
    if len(axles) != n:
        return [[i] for i in range(n)]
    return axle_groups([str(a.get("load_group") or "") for a in axles])


INDEX_VARIANTS = ("study", "tandem", "min_axle")
"""Combined index variants: the study's (eq 5.13/5.26 as written), normalised tandem, weakest axle."""

INDEX_LABELS = {
    "study": "study (eq 5.13/5.26 as written)",
    "tandem": "normalised tandem (group mean)",
    "min_axle": "weakest axle (min)",
}
"""Short labels of the variants for figures."""


def stability_indices(result) -> dict[str, np.ndarray]:
    """``axle<i>`` indices and the combined ones: ``study``, ``tandem`` and ``min_axle``."""
    idx = axle_indices(result)
    out = {f"axle{i + 1}": v for i, v in enumerate(idx)}
    out["study"] = study_index(idx)
    out["tandem"] = tandem_index(idx, load_groups(result))
    out["min_axle"] = min_axle_index(idx)
    return out


def summary(result) -> dict[str, float | int | str]:
    """One row of figures for a run: every registered metric (:mod:`axlewise.metrics.registry`)
    in registration order: energies [kWh], normalised energy, indices, closure, ...."""
    return _registry.compute(result)


# --------------------------------------------------------------------------- built-in metrics
def _basics(result) -> dict:
    t = result.table
    time_s = t["time_s"].to_numpy(dtype=np.float64)
    return {
        "stop_reason": result.stop_reason,
        "time_s": float(time_s[-1] - time_s[0]),
        "distance_m": float(t["distance_m"].to_numpy()[-1] - t["distance_m"].to_numpy()[0]),
        "n_axles": int(result.n_axles),
    }


def _energies(result) -> dict:
    row: dict = {f"energy_{k}_kwh": v for k, v in energies_kwh(result).items()}
    row["normalised_energy"] = normalised_energy(result)
    row.update(energy_accounting(result))
    return row


def _indices(result) -> dict:
    time_s = result.table["time_s"].to_numpy(dtype=np.float64)
    ind = stability_indices(result)
    row: dict = {}
    for name in INDEX_VARIANTS:
        row[f"index_{name}_twa"] = time_weighted_average(ind[name], time_s)
        for p in (5, 20, 50):
            row[f"index_{name}_p{p}"] = time_weighted_percentile(ind[name], time_s, p)
    return row


def _lateral_deviation(result) -> dict:
    t = result.table
    if "lateral_deviation_m" not in t.columns:
        return {}
    ey = np.abs(t["lateral_deviation_m"].to_numpy(dtype=np.float64))
    # without the U-turn of a mirrored route (metadata['turnaround_m'] plus a margin)
    road = on_road_mask(result)
    return {
        "lateral_deviation_max_m": float(np.nanmax(ey)),
        "lateral_deviation_max_on_road_m": float(np.nanmax(ey[road]))
        if road.any()
        else float("nan"),
    }


def _timing(result) -> dict:
    return {
        k: float(result.metadata[k])
        for k in ("wall_time_s", "real_time_factor")
        if k in result.metadata
    }


def _register_builtins() -> None:
    M = _registry.Metric
    group = _registry.register_group
    group(
        _basics,
        [
            M("stop_reason", "stop reason", "", terminal=10, report=10),
            M("time_s", "time", "s", ".1f", report=20),
            M("distance_m", "distance", "m", ".1f", report=30),
            M("n_axles", "axles", "", "d"),
        ],
    )
    names = {
        "slip_long": "tyre slip, long.",
        "slip_lat": "tyre slip, lat.",
        "rolling": "rolling resistance",
        "aero": "aerodynamic drag",
        "brake": "friction brakes",
        "roll_damping": "roll dampers",
        "em": "machine losses",
        "transmission": "transmission",
        "conversion": "battery and inverter",
    }
    terminal = {"battery": 20, "em": 30, "transmission": 40, "slip_long": 50, "brake": 60}
    report = {
        "battery": 80,
        "em": 81,
        "transmission": 82,
        "slip_long": 83,
        "slip_lat": 84,
        "rolling": 85,
        "brake": 86,
        "aero": 87,
        "conversion": 88,
    }
    energy = [
        M(f"energy_{c}_kwh", names[c], "kWh", terminal=terminal.get(c, 0), report=report.get(c, 0))
        for c in LOSS_CATEGORIES
    ]
    energy.append(M("energy_battery_kwh", "battery energy", "kWh", terminal=20, report=80))
    energy += [
        M("normalised_energy", "normalised energy", "-", ".5f", terminal=70, report=40),
        M("battery_kwh_per_km_raw", "battery", "kWh/km"),
        M("battery_kwh_per_km_corrected", "battery, net of stored energy", "kWh/km"),
        M("efficiency_battery_to_wheel", "battery-to-wheel efficiency", "-"),
        M("regen_recovery", "regenerative recovery", "-"),
    ]
    energy += [
        M(f"loss_share_{c}", f"share of the losses: {names[c]}", "-") for c in LOSS_CATEGORIES
    ]
    group(_energies, energy)
    words = {"study": "study", "tandem": "tandem mean", "min_axle": "min axle"}
    ranks = {
        ("study", "twa"): 50,
        ("study", "p5"): 51,
        ("study", "p20"): 52,
        ("study", "p50"): 53,
        ("tandem", "p20"): 60,
        ("min_axle", "p20"): 70,
    }
    term = {"study": 80, "tandem": 90, "min_axle": 100}
    idx = []
    for v in INDEX_VARIANTS:
        for stat in ("twa", "p5", "p20", "p50"):
            what = "time-weighted mean" if stat == "twa" else stat.upper()
            idx.append(
                M(
                    f"index_{v}_{stat}",
                    f"{what} lateral index, {words[v]}",
                    "-",
                    terminal=term[v] if stat == "p20" else 0,
                    report=ranks.get((v, stat), 0),
                    multi_axle_only=v == "tandem",
                )
            )
    group(_indices, idx)
    group(
        _lateral_deviation,
        [
            M("lateral_deviation_max_m", "largest lateral deviation", "m", report=101),
            M(
                "lateral_deviation_max_on_road_m",
                "largest lateral deviation on the road",
                "m",
                report=100,
            ),
        ],
    )
    _registry.register(
        M(
            "switch_count",
            "machine switch-ons",
            "",
            ".0f",
            fn=lambda r: int(sum(switch_counts(r).values())),
            terminal=110,
            report=90,
        )
    )
    group(
        wheel_slip_figures,
        [
            M("slip_spell_max_s", "longest wheel-slip spell", "s"),
            M("slip_time_max_s", "wheel slip, worst wheel", "s"),
            M("lock_spell_max_s", "longest locked spell", "s"),
            M("abs_time_max_s", "ABS active, worst wheel", "s"),
            M("tcs_time_max_s", "traction control active, worst wheel", "s"),
            M("hill_hold_time_s", "hill hold active", "s"),
        ],
    )
    group(
        slip_energy_shares,
        [
            M("slip_long_share_traction", "long. slip energy / traction work, driving", "-", ".4f"),
            M("slip_long_share_work", "long. slip energy / all wheel work", "-", ".4f"),
            M("slip_long_per_traction", "all long. slip energy / traction work", "-", ".4f"),
        ],
    )
    _registry.register(
        M(
            "closure_error",
            "energy closure",
            "-",
            ".1e",
            fn=lambda r: energy_balance(r)["closure_error"],
            terminal=120,
            report=110,
        )
    )
    group(
        _timing,
        [
            M("wall_time_s", "wall time", "s", ".1f", report=130),
            M("real_time_factor", "real-time factor", "", ".0f", terminal=130, report=120),
        ],
    )


_register_builtins()


__all__ = [
    "INDEX_LABELS",
    "INDEX_VARIANTS",
    "LOSS_CATEGORIES",
    "STUDY_NORMALISED_CATEGORIES",
    "axle_groups",
    "axle_index",
    "axle_indices",
    "axle_margin_n",
    "energies_kwh",
    "energy_accounting",
    "energy_balance",
    "final_energy_j",
    "gained",
    "friction_circle_instant_m",
    "friction_circle_instant_of",
    "hold_weights",
    "load_groups",
    "max_tyre_utilisation",
    "min_axle_index",
    "normalised_energy",
    "on_road_mask",
    "stability_indices",
    "study_index",
    "summary",
    "switch_count",
    "switch_counts",
    "tandem_index",
    "turnaround_window_m",
    "tyre_utilisation",
    "time_weighted_average",
    "time_weighted_percentile",
    "time_weighted_percentile_curve",
    "wheel_lateral_limit_n",
    "wheel_margins_n",
    "slip_energy_shares",
    "wheel_slip_figures",
]
