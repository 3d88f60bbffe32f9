"""TOML loading, preset registry, dotted-path overrides and error translation.

Presets live in ``axlewise/data/<kind>/*.toml``; a user file can be given by path instead of
a name. Any problem is raised as :class:`axlewise.errors.InputError` naming the file, the line
(when it can be found), the field and the value.
"""

from __future__ import annotations

import copy
import difflib
import re
import tomllib
from collections.abc import Iterable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from ..errors import InputError, describe
from .machine import MachineSpec
from .sim import DriverSpec, SimSpec
from .tyre import TyreSpec
from .vehicle import AxleSpec, BatterySpec, BrakeSpec, DriveUnitSpec, VehicleSpec

KINDS = ("vehicles", "machines", "tyres", "routes")
_FILE_SUFFIXES = {".toml", ".csv", ".vdri", ".gpx", ".tir", ".vmap", ".xodr", ".json", ".txt"}


# --------------------------------------------------------------------------- registry
def data_dir(kind: str) -> Path:
    """Folder of the packaged presets of one kind."""
    return Path(str(resources.files("axlewise") / "data" / kind))


def preset_names(kind: str) -> list[str]:
    """Names of the packaged presets of one kind ('vehicles', 'machines', 'tyres', 'routes')."""
    d = data_dir(kind)
    return sorted(p.stem for p in d.glob("*.toml"))


def resolve_path(kind: str, name_or_path: str | Path, base: Path | None = None) -> Path:
    """Find the file for a preset name or a path (relative paths also tried against ``base``)."""
    s = str(name_or_path).strip()
    singular = kind.rstrip("s")
    candidates = [Path(s)]
    if base is not None and not Path(s).is_absolute():
        candidates.insert(0, base / s)
    looks_like_path = any(c in s for c in "/\\") or Path(s).suffix.lower() in _FILE_SUFFIXES
    for c in candidates:
        if looks_like_path and c.is_file():
            return c
    preset = data_dir(kind) / f"{s}.toml"
    if not looks_like_path and preset.is_file():
        return preset
    if looks_like_path:
        raise InputError(f"{singular} file not found", source=s)
    names = preset_names(kind)
    close = difflib.get_close_matches(s, names, n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    raise InputError(
        f"unknown {singular} '{s}'; valid names: {', '.join(names)} (or give a path to a .toml file){hint}"
    )


# --------------------------------------------------------------------------- TOML + lines
def read_toml(path: Path) -> tuple[dict[str, Any], dict[str, int]]:
    """Read a TOML file; return the data and a map dotted-path -> line number."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read file: {exc}", source=path) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise InputError(
            f"malformed TOML: {exc}", source=path, line=int(m.group(1)) if m else None
        ) from None
    return data, _key_lines(text)


_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-\" ]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+)\s*=")


def _key_lines(text: str) -> dict[str, int]:
    """Best-effort map from dotted paths (``axles[1].drive.gear_ratio``) to 1-based lines."""
    lines: dict[str, int] = {}
    counters: dict[str, int] = {}
    current = ""
    for n, raw in enumerate(text.splitlines(), 1):
        h = _HEADER.match(raw)
        if h:
            parts = [p.strip().strip('"') for p in h.group(2).split(".")]
            path = ""
            for k, p in enumerate(parts):
                path = f"{path}.{p}" if path else p
                last = k == len(parts) - 1
                if last and h.group(1) == "[[":
                    counters[path] = counters.get(path, 0) + 1
                    path = f"{path}[{counters[path] - 1}]"
                elif path in counters:
                    path = f"{path}[{counters[path] - 1}]"
            current = path
            lines.setdefault(current, n)
            continue
        m = _KEY.match(raw)
        if m:
            key = f"{current}.{m.group(1)}" if current else m.group(1)
            lines.setdefault(key, n)
    return lines


def _line_for(lines: Mapping[str, int], loc: str) -> int | None:
    while loc:
        if loc in lines:
            return lines[loc]
        loc = re.sub(r"(\.[^.\[\]]+|\[\d+\])$", "", loc) if ("." in loc or "[" in loc) else ""
    return None


def loc_to_path(loc: Iterable[Any]) -> str:
    """Pydantic location tuple -> dotted path with [i] indices."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out = f"{out}.{part}" if out else str(part)
    return out


#: problems listed in one InputError; the rest are counted
MAX_PROBLEMS = 10
_NON_FINITE_TEXT = {
    "nan": "NaN",
    "+nan": "NaN",
    "-nan": "NaN",
    "inf": "inf",
    "+inf": "inf",
    "infinity": "inf",
    "+infinity": "inf",
    "-inf": "-inf",
    "-infinity": "-inf",
}


def _non_finite(value: Any) -> str | None:
    """``"NaN"``, ``"inf"`` or ``"-inf"`` when the value is (or spells) one, else None."""
    if isinstance(value, str):
        return _NON_FINITE_TEXT.get(value.strip().lower())
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        and not hasattr(value, "__float__")
    ):
        return None
    try:
        f = float(value)
    except (TypeError, ValueError):
        return None
    if f != f:
        return "NaN"
    if f in (float("inf"), float("-inf")):
        return "inf" if f > 0 else "-inf"
    return None


def _problem(
    e: Mapping[str, Any], model: type[BaseModel], prefix: str, lines: Mapping[str, int] | None
):
    """One pydantic error -> (message, field path, line, value)."""
    loc = [p for p in e["loc"] if p not in ("function-after", "function-before")]
    path = loc_to_path(loc)
    full = f"{prefix}.{path}" if prefix and path else (prefix or path)
    msg = str(e["msg"]).removeprefix("Value error, ")
    value = e.get("input", ...)
    bad = None if isinstance(value, Mapping | list | tuple) else _non_finite(value)
    if e["type"] == "extra_forbidden":
        key = str(loc[-1]) if loc else "?"
        allowed = _allowed_keys(model, loc[:-1])
        close = difflib.get_close_matches(key, allowed, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        msg = f"unknown key '{key}'" + (
            f"; allowed keys here: {', '.join(allowed)}" if allowed else ""
        )
        msg += hint
        value = ...
    elif e["type"] == "missing":
        msg = f"missing required key '{loc[-1]}'" if loc else "missing required value"
        value = ...
    elif bad is not None:
        # "less than or equal to 100000 (got nan)" hides the real problem
        msg, value = f"{bad} is not allowed (a finite number is needed)", ...
    elif isinstance(value, Mapping | list | tuple) and e["type"] not in (
        "model_type",
        "dict_type",
        "list_type",
        "tuple_type",
    ):
        value = ...  # a whole table or list says nothing the field and message do not
    line = _line_for(lines or {}, path) if lines else None
    return msg, full or None, line, value


def validation_to_input_error(
    exc: ValidationError,
    model: type[BaseModel],
    source: str | Path | None,
    lines: Mapping[str, int] | None = None,
    prefix: str = "",
) -> InputError:
    """Turn a pydantic ValidationError into one InputError naming the field and line.

    The first problem (a misspelt key first) is the error's message, field and line; the
    others follow, one a line, up to :data:`MAX_PROBLEMS` in all, and the rest are counted.
    """
    errors = exc.errors(include_url=False)
    # a misspelt key shows up as "extra" + "missing": report the misspelling
    errors.sort(key=lambda err: err["type"] != "extra_forbidden")
    msg, full, line, value = _problem(errors[0], model, prefix, lines)
    more = [
        describe(*(lambda m, f, ln, v: (m, None, f, ln, v))(*_problem(e, model, prefix, lines)))
        for e in errors[1:MAX_PROBLEMS]
    ]
    rest = len(errors) - 1 - len(more)
    if rest:
        more.append(f"and {rest} more problem{'s' if rest > 1 else ''}")
    return InputError(msg, source=source, location=full, line=line, value=value, more=more)


def _allowed_keys(model: type[BaseModel], loc: Iterable[Any]) -> list[str]:
    cur: Any = model
    for part in loc:
        if isinstance(part, int):
            continue
        if (
            not (isinstance(cur, type) and issubclass(cur, BaseModel))
            or part not in cur.model_fields
        ):
            return []
        cur = _inner_model(cur.model_fields[part].annotation)
    if isinstance(cur, type) and issubclass(cur, BaseModel):
        return list(cur.model_fields)
    return []


def _inner_model(annotation: Any) -> Any:
    args = getattr(annotation, "__args__", None)
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for a in args or ():
        inner = _inner_model(a)
        if inner is not None:
            return inner
    return None


# --------------------------------------------------------------------------- overrides
_SEG = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[-?\d+\])*)")
# shorthand: fields of the drive unit and brake may be addressed on the axle directly
_AXLE_ALIASES = {
    **{k: "drive" for k in DriveUnitSpec.model_fields},
    "force_max_n": "brake",
    "time_constant_s": "brake",
}


def parse_override(text: str) -> tuple[str, Any]:
    """``'axles[1].gear_ratio=20'`` -> ``('axles[1].gear_ratio', 20)``; values parsed as TOML."""
    if "=" not in text:
        raise InputError(
            "an override must look like path=value, e.g. mass_kg=20000", source="--set", value=text
        )
    path, raw = (s.strip() for s in text.split("=", 1))
    if not path:
        raise InputError("an override needs a path before '='", source="--set", value=text)
    return path, parse_value(raw)


def parse_value(raw: str) -> Any:
    """Parse a scalar or array as TOML (``20``, ``1e5``, ``true``, ``[1, 2]``); else keep the string."""
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw


def _split_path(path: str) -> list[str | int]:
    parts: list[str | int] = []
    for seg in path.split("."):
        m = _SEG.fullmatch(seg.strip())
        if not m:
            raise InputError(
                "malformed override path; use names and [index], e.g. axles[1].drive.gear_ratio",
                source="--set",
                value=path,
            )
        parts.append(m.group(1))
        parts.extend(int(i) for i in re.findall(r"\[(-?\d+)\]", m.group(2)))
    return parts


def apply_overrides(
    data: dict[str, Any], overrides: Mapping[str, Any], model: type[BaseModel], root: str
) -> dict[str, Any]:
    """Apply dotted-path overrides to a raw spec dict (a deep copy is returned).

    A leading ``root.`` (e.g. ``vehicle.``) is accepted and dropped. Unknown paths and
    out-of-range indices are errors naming the path and the allowed keys.
    """
    out = copy.deepcopy(data)
    for path, value in overrides.items():
        p = path[len(root) + 1 :] if path.startswith(root + ".") else path
        parts = _split_path(p)
        cur: Any = out
        cur_model: Any = model
        walked = ""
        for k, part in enumerate(parts):
            last = k == len(parts) - 1
            if isinstance(part, int):
                if not isinstance(cur, list):
                    raise InputError(
                        f"'{walked}' is not a list; it cannot take an index",
                        source="--set",
                        location=path,
                    )
                if not -len(cur) <= part < len(cur):
                    raise InputError(
                        f"index {part} is out of range: '{walked}' has {len(cur)} entries (0..{len(cur) - 1})",
                        source="--set",
                        location=path,
                    )
                walked += f"[{part}]"
                if last:
                    cur[part] = value
                else:
                    cur = cur[part]
                continue
            fields = list(cur_model.model_fields) if cur_model is not None else []
            if cur_model is AxleSpec and part not in fields and part in _AXLE_ALIASES:
                sub = _AXLE_ALIASES[part]
                if not isinstance(cur.get(sub), dict):
                    raise InputError(
                        f"'{walked}' has no {sub} unit, so it has no '{part}'",
                        source="--set",
                        location=path,
                    )
                cur = cur[sub]
                cur_model = _inner_model(AxleSpec.model_fields[sub].annotation)
                walked += f".{sub}"
                fields = list(cur_model.model_fields)
            if part not in fields:
                close = difflib.get_close_matches(part, fields, n=1)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                raise InputError(
                    f"unknown override path: no key '{part}' under '{walked or root}'; allowed: {', '.join(fields)}{hint}",
                    source="--set",
                    location=path,
                )
            walked = f"{walked}.{part}" if walked else part
            if last:
                cur[part] = value
            else:
                if part not in cur or cur[part] is None:
                    cur[part] = {}
                # a table whose spec depends on another field (TyreSpec.params: the model's)
                hook = getattr(cur_model, "section_model", None)
                sub = hook(part, cur) if hook is not None else None
                cur = cur[part]
                cur_model = sub or _inner_model(cur_model.model_fields[part].annotation)
    return out


# --------------------------------------------------------------------------- loaders
def _validate(
    model: type[BaseModel],
    data: dict[str, Any],
    source: Path | str,
    lines: Mapping[str, int] | None,
):
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise validation_to_input_error(exc, model, source, lines) from None


def _load_ref(kind: str, ref: Any, base: Path, where: str, source: Path) -> dict[str, Any]:
    """A reference to another preset (name or path) or an inline table -> raw dict."""
    if isinstance(ref, dict):
        return ref
    if not isinstance(ref, str):
        raise InputError(
            f"expected a {kind.rstrip('s')} name, a path or a table",
            source=source,
            location=where,
            value=ref,
        )
    try:
        path = resolve_path(kind, ref, base)
    except InputError as exc:
        raise InputError(exc.message, source=source, location=where, value=ref) from None
    if kind == "tyres" and path.suffix.lower() == ".tir":  # a PAC2002 property file, as it is
        return _read_tir(path).model_dump()
    data, lines = read_toml(path)
    model = MachineSpec if kind == "machines" else TyreSpec
    if kind == "machines" and data.get("loss_map"):
        lm = Path(data["loss_map"])
        if not lm.is_absolute():
            data["loss_map"] = str((path.parent / lm).resolve())
    _validate(model, data, path, lines)  # errors name the referenced file
    return data


def _resolve_vehicle_refs(data: dict[str, Any], base: Path, source: Path) -> dict[str, Any]:
    axles = data.get("axles")
    if not isinstance(axles, list):
        return data
    for i, ax in enumerate(axles):
        if not isinstance(ax, dict):
            continue
        if "tyre" in ax:
            ax["tyre"] = _load_ref("tyres", ax["tyre"], base, f"axles[{i}].tyre", source)
        drive = ax.get("drive")
        if isinstance(drive, dict) and "machine" in drive:
            drive["machine"] = _load_ref(
                "machines", drive["machine"], base, f"axles[{i}].drive.machine", source
            )
    return data


def load_vehicle(
    name_or_path: str | Path, overrides: Mapping[str, Any] | Iterable[str] | None = None
) -> VehicleSpec:
    """Load a vehicle preset by name (``rigid-4x4``) or a TOML file, with optional overrides.

    Parameters
    ----------
    name_or_path
        Preset name or path to a vehicle TOML file.
    overrides
        ``{"axles[1].gear_ratio": 20}`` or ``["mass_kg=20000"]``. Overriding ``mass_kg`` without
        touching any ``static_load_kg`` scales all static axle loads in proportion (the CoG
        position stays where it was).
    """
    path = resolve_path("vehicles", name_or_path)
    data, lines = read_toml(path)
    data = _resolve_vehicle_refs(data, path.parent, path)
    ov = normalise_overrides(overrides)
    if ov:
        data = _apply_vehicle_overrides(data, ov)
        data = _resolve_vehicle_refs(data, path.parent, path)
        source: str | Path = f"{path} with overrides"
        lines = {}
    else:
        source = path
    return _validate(VehicleSpec, data, source, lines)


def override_vehicle(
    spec: VehicleSpec, overrides: Mapping[str, Any] | Iterable[str] | None
) -> VehicleSpec:
    """A validated copy of an in-memory vehicle spec with overrides, the same rules as :func:`load_vehicle`."""
    ov = normalise_overrides(overrides)
    if not ov:
        return spec
    return _validate(VehicleSpec, _apply_vehicle_overrides(spec.model_dump(), ov), "--set", {})


def _apply_vehicle_overrides(data: dict, ov: dict[str, Any]) -> dict:
    # overriding mass_kg without touching any static_load_kg scales the static axle loads in
    # proportion, so the CoG stays where it was (one rule for presets, files and specs)
    data = apply_overrides(data, ov, VehicleSpec, "vehicle")
    touched_loads = any("static_load_kg" in k for k in ov)
    mass_key = next((k for k in ov if k in ("mass_kg", "vehicle.mass_kg")), None)
    if mass_key and not touched_loads and isinstance(data.get("axles"), list):
        old = sum(float(a.get("static_load_kg", 0.0)) for a in data["axles"] if isinstance(a, dict))
        new = ov[mass_key]
        if old > 0 and isinstance(new, int | float) and new > 0:
            for a in data["axles"]:
                a["static_load_kg"] = float(a["static_load_kg"]) * new / old
    return data


#: override prefixes of the settings that are not the vehicle's (``sim.plant_dt_s``, ``driver.*``)
OVERRIDE_PREFIXES = ("sim.", "driver.", "strategy.")


def split_overrides(overrides: Mapping[str, Any], strip: bool = True) -> tuple[dict, dict, dict]:
    """``(vehicle, sim, driver)`` overrides: ``sim.*`` and ``driver.*`` go to their specs (the
    prefix removed when ``strip``), ``strategy.*`` to none of them (the strategy's parameters,
    resolved per strategy by ``control.allocation.params``), everything else is the vehicle's.
    The one place of this rule."""
    veh: dict[str, Any] = {}
    sim: dict[str, Any] = {}
    drv: dict[str, Any] = {}
    for k, v in overrides.items():
        if k.startswith("strategy."):
            continue
        if k.startswith("sim."):
            sim[k[4:] if strip else k] = v
        elif k.startswith("driver."):
            drv[k[7:] if strip else k] = v
        else:
            veh[k] = v
    return veh, sim, drv


def normalise_overrides(overrides: Mapping[str, Any] | Iterable[str] | None) -> dict[str, Any]:
    """Accept a mapping or ``path=value`` strings; return a mapping."""
    if overrides is None:
        return {}
    if isinstance(overrides, Mapping):
        return dict(overrides)
    out: dict[str, Any] = {}
    for item in overrides:
        k, v = parse_override(item)
        out[k] = v
    return out


def load_machine(
    name_or_path: str | Path, overrides: Mapping[str, Any] | Iterable[str] | None = None
) -> MachineSpec:
    """Load a machine preset (``pmsm-300kw``, ``im-300kw``) or a machine TOML file."""
    path = resolve_path("machines", name_or_path)
    data, lines = read_toml(path)
    if data.get("loss_map") and not Path(data["loss_map"]).is_absolute():
        data["loss_map"] = str((path.parent / data["loss_map"]).resolve())
    ov = normalise_overrides(overrides)
    if ov:
        data = apply_overrides(data, ov, MachineSpec, "machine")
    return _validate(MachineSpec, data, path, lines)


def load_tyre(
    name_or_path: str | Path, overrides: Mapping[str, Any] | Iterable[str] | None = None
) -> TyreSpec:
    """Load a tyre preset, a tyre TOML file or a PAC2002 ``.tir`` property file
    (:func:`axlewise.vehicle.tir.read_tir`); a vehicle TOML may name any of them
    (``tyre = "my-tyre.tir"``, relative to the vehicle file)."""
    path = resolve_path("tyres", name_or_path)
    if path.suffix.lower() == ".tir":
        data, lines = _read_tir(path).model_dump(), {}
    else:
        data, lines = read_toml(path)
    ov = normalise_overrides(overrides)
    if ov:
        data = apply_overrides(data, ov, TyreSpec, "tyre")
    return _validate(TyreSpec, data, path, lines)


def _read_tir(path: Path) -> TyreSpec:
    from ..vehicle.tir import read_tir  # the reader lives with the tyre model

    return read_tir(path)


def load_driver(overrides: Mapping[str, Any] | Iterable[str] | None = None) -> DriverSpec:
    """Default driver settings with optional overrides (``speed_kp_n_per_mps=5000``)."""
    data = apply_overrides({}, normalise_overrides(overrides), DriverSpec, "driver")
    return _validate(DriverSpec, data, "--set", None)


def load_sim(overrides: Mapping[str, Any] | Iterable[str] | None = None) -> SimSpec:
    """Default simulation settings with optional overrides (``plant_dt_s=0.001``)."""
    data = apply_overrides({}, normalise_overrides(overrides), SimSpec, "sim")
    return _validate(SimSpec, data, "--set", None)


__all__ = [
    "AxleSpec",
    "BatterySpec",
    "BrakeSpec",
    "DriveUnitSpec",
    "apply_overrides",
    "load_driver",
    "load_machine",
    "load_sim",
    "load_tyre",
    "load_vehicle",
    "preset_names",
    "split_overrides",
    "read_toml",
    "resolve_path",
]
