"""Open-loop scenario helpers: run the plant from Python with a per-step control callback.

Used by the validation tests and for quick experiments; the simulation loop proper
(:mod:`axlewise.sim`) runs the plant inside its own compiled loop instead.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .layout import IN_MU, input_size, output_size
from .params import PlantParams
from .plant import plant_step


def make_inputs(p: PlantParams, mu: float = 0.8) -> np.ndarray:
    """A zero input vector with road friction ``mu``."""
    u = np.zeros(input_size(p.n_axles))
    u[IN_MU] = mu
    return u


def simulate(
    p: PlantParams,
    state: np.ndarray,
    dt: float,
    n_steps: int,
    control: Callable[[int, np.ndarray, np.ndarray], None] | None = None,
    inputs: np.ndarray | None = None,
    record_every: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """Run ``n_steps`` plant steps; ``control(k, state, u)`` may edit the inputs ``u`` in place.

    Returns
    -------
    states, outputs : ndarray
        Rows every ``record_every`` steps (state after the step, outputs of the step); the
        initial state is row 0 of ``states`` (and a zero row of ``outputs``).
    """
    u = make_inputs(p) if inputs is None else inputs.copy()
    out = np.zeros(output_size(p.n_axles))
    n_rec = n_steps // record_every + 1
    states = np.zeros((n_rec, state.size))
    outs = np.zeros((n_rec, out.size))
    states[0] = state
    j = 1
    for k in range(n_steps):
        if control is not None:
            control(k, state, u)
        plant_step(state, u, p, dt, out)
        if (k + 1) % record_every == 0 and j < n_rec:
            states[j] = state
            outs[j] = out
            j += 1
    return states[:j], outs[:j]
