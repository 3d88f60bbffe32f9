"""Tyre spec: geometry, rolling resistance and the tyre model's parameters (PAC2002 Magic
Formula by default, or any model of :mod:`axlewise.vehicle.tyres`)."""

from __future__ import annotations

from typing import Any

from pydantic import Field, SerializeAsAny, ValidationInfo, field_validator, model_validator

from .base import Spec


class MagicFormulaSpec(Spec):
    """Magic Formula coefficients, PAC2002 naming (lower case), without camber terms' effect
    on a road with no camber set. Defaults are the neutral values of the PAC2002 property file.

    Reference: H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., 2012, ch. 4.3.2 (eq 4.E1-4.E78).
    """

    fnomin_n: float = Field(gt=0, description="nominal load Fz0 [N]")
    # longitudinal, pure slip
    pcx1: float = 1.65
    pdx1: float = 1.0
    pdx2: float = 0.0
    pdx3: float = 0.0
    pex1: float = 0.0
    pex2: float = 0.0
    pex3: float = 0.0
    pex4: float = 0.0
    pkx1: float = 20.0
    pkx2: float = 0.0
    pkx3: float = 0.0
    phx1: float = 0.0
    phx2: float = 0.0
    pvx1: float = 0.0
    pvx2: float = 0.0
    # longitudinal, combined slip
    rbx1: float = 10.0
    rbx2: float = 6.0
    rcx1: float = 1.0
    rex1: float = 0.0
    rex2: float = 0.0
    rhx1: float = 0.0
    # lateral, pure slip
    pcy1: float = 1.3
    pdy1: float = 0.9
    pdy2: float = 0.0
    pdy3: float = 0.0
    pey1: float = 0.0
    pey2: float = 0.0
    pey3: float = 0.0
    pey4: float = 0.0
    pky1: float = -15.0
    pky2: float = 1.7
    pky3: float = 0.0
    phy1: float = 0.0
    phy2: float = 0.0
    phy3: float = 0.0
    pvy1: float = 0.0
    pvy2: float = 0.0
    pvy3: float = 0.0
    pvy4: float = 0.0
    # lateral, combined slip
    rby1: float = 7.0
    rby2: float = 2.5
    rby3: float = 0.0
    rcy1: float = 1.0
    rey1: float = 0.0
    rey2: float = 0.0
    rhy1: float = 0.0
    rhy2: float = 0.0
    rvy1: float = 0.0
    rvy2: float = 0.0
    rvy3: float = 0.0
    rvy4: float = 0.0
    rvy5: float = 0.0
    rvy6: float = 0.0
    # scaling factors
    lfzo: float = 1.0
    lmux: float = 1.0
    lmuy: float = 1.0
    lkx: float = 1.0
    lky: float = 1.0
    lcx: float = 1.0
    lcy: float = 1.0
    lex: float = 1.0
    ley: float = 1.0
    lhx: float = 1.0
    lhy: float = 1.0
    lvx: float = 1.0
    lvy: float = 1.0
    lxal: float = 1.0
    lyka: float = 1.0
    lvyka: float = 1.0


class TyreSpec(Spec):
    """One tyre (a dual-tyre wheel end is two of these, see ``AxleSpec.dual_tyres``).

    ``model`` names the tyre model (:mod:`axlewise.vehicle.tyres`): ``"pac2002"`` (default)
    takes its coefficients from the ``[mf]`` table, every other model from ``[params]``
    (validated by the spec its module declares).

    ``mf_reference_mu`` is the road friction at which the tyre-model coefficients were
    measured; the simulation scales the peak friction by ``mu / mf_reference_mu``.
    """

    name: str = Field(min_length=1)
    description: str = ""
    source: str = ""
    size: str = ""
    model: str = Field(
        default="pac2002",
        description="tyre model: a name registered in axlewise.vehicle.tyres.MODELS",
    )
    unloaded_radius_m: float = Field(gt=0.2, le=1.0)
    rolling_radius_m: float = Field(gt=0.2, le=1.0, description="effective rolling radius [m]")
    rolling_resistance_coefficient: float = Field(ge=0, le=0.05, description="C_rr [-]")
    inertia_kgm2: float = Field(gt=0, le=100, description="spin inertia of tyre + rim [kg m^2]")
    vertical_stiffness_n_per_m: float = Field(default=1.0e6, gt=0)
    load_max_n: float = Field(gt=0, description="rated load capacity of one tyre [N]")
    relaxation_length_m: float = Field(default=0.6, gt=0, le=5.0)
    mf_reference_mu: float = Field(default=1.0, gt=0, le=1.5)
    mf_include_shifts: bool = Field(
        default=False,
        description=(
            "evaluate the Magic Formula horizontal/vertical shifts (conicity, ply-steer, "
            "kappa-induced side force); off = a left/right-symmetric tyre whose slip losses "
            "are never negative"
        ),
    )
    low_speed_mps: float = Field(
        default=1.0,
        gt=0,
        le=5.0,
        description="slip regularisation speed (VXLOW) [m/s]: slips use max(|v_x|, this)",
    )
    mf: MagicFormulaSpec | None = Field(
        default=None, description="PAC2002 coefficients (model 'pac2002')"
    )
    params: SerializeAsAny[Spec] | None = Field(
        default=None, description="parameters of a model other than 'pac2002'"
    )

    @classmethod
    def section_model(cls, field: str, data: Any) -> type[Spec] | None:
        """The spec of the table ``field`` of the raw tyre ``data`` when it depends on the model
        (``params``: the model's ``PARAMS``), else None (for ``--set ...tyre.params.<key>``)."""
        if field != "params" or not isinstance(data, dict):
            return None
        from ..vehicle.tyres import BY_NAME

        m = BY_NAME.get(data.get("model", "pac2002"))
        return m.module.PARAMS if m is not None else None

    @field_validator("model")
    @classmethod
    def _known_model(cls, v: str) -> str:
        from ..vehicle.tyres import model_names  # (the registry imports the compiled models)

        if v not in model_names():
            raise ValueError(f"unknown tyre model; allowed: {', '.join(model_names())}")
        return v

    @field_validator("params", mode="before")
    @classmethod
    def _model_params(cls, v: Any, info: ValidationInfo) -> Any:
        model = info.data.get("model")
        if model is None:  # the model name is wrong: that is the error to report
            return None
        if isinstance(v, dict):
            from ..vehicle.tyres import get_model

            spec = get_model(model).module.PARAMS
            if spec is None:
                raise ValueError(f"tyre model '{model}' takes [mf], not [params]")
            return spec.model_validate(v)
        return v

    @model_validator(mode="after")
    def _sections(self) -> TyreSpec:
        from ..vehicle.tyres import get_model

        spec = get_model(self.model).module.PARAMS
        if spec is None:  # PAC2002: the [mf] table
            if self.mf is None:
                raise ValueError(f"tyre model '{self.model}' needs its coefficients in [mf]")
            if self.params is not None:
                raise ValueError(f"tyre model '{self.model}' takes [mf], not [params]")
        else:
            if self.params is None:
                raise ValueError(f"tyre model '{self.model}' needs its parameters in [params]")
            if not isinstance(self.params, spec):
                raise ValueError(f"[params] of tyre model '{self.model}' must be a {spec.__name__}")
            if self.mf is not None:
                raise ValueError(f"tyre model '{self.model}' takes [params], not [mf]")
        return self
