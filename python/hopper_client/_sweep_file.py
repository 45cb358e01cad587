"""Sweep files and sweep dictionaries as the wire's SweepSpec (docs/sweeps.md).

The scene is mapped onto the wire's Scene by field name, as the C++ client does: the YAML key
`hopper.outlet_width_m` is Scene.hopper.outlet_width_m. Ranges, required keys and cross-field
rules are the server's to check; it answers with the key, the value and the allowed range.
"""

from __future__ import annotations

import os
from typing import Any, Mapping

import yaml
from google.protobuf.descriptor import FieldDescriptor

from hopper.v1 import scene_pb2, service_pb2


class SweepFileError(ValueError):
    """A sweep or scene that cannot become a SweepSpec; the message names the file and the key."""


def _number(value: Any) -> Any:
    """A YAML scalar as a number where it reads as one: YAML 1.1 (PyYAML) leaves 5.0e7 a string,
    while scene files, read by yaml-cpp on the C++ side, take it as 5e7."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def _set_scene_fields(message, values: Mapping[str, Any], prefix: str, source: str) -> None:
    if not isinstance(values, Mapping):
        raise SweepFileError(f"{source}: {prefix or 'the scene'}: expected a mapping of keys")
    for key, value in values.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        field = message.DESCRIPTOR.fields_by_name.get(str(key))
        if field is None:
            raise SweepFileError(f"{source}: {name}: unknown scene key (hopper scene-keys lists them)")
        if field.type == FieldDescriptor.TYPE_MESSAGE:
            _set_scene_fields(getattr(message, field.name), value, name, source)
        elif field.type == FieldDescriptor.TYPE_DOUBLE:
            value = _number(value)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SweepFileError(f"{source}: {name}: {value!r} is not a number")
            setattr(message, field.name, float(value))
        elif field.type == FieldDescriptor.TYPE_INT64:
            value = _number(value)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value):
                raise SweepFileError(f"{source}: {name}: {value!r} is not a whole number")
            setattr(message, field.name, int(value))
        else:
            setattr(message, field.name, str(value))


def scene_message(scene: Mapping[str, Any], source: str = "scene") -> scene_pb2.Scene:
    """A scene given as a (nested) mapping of scene-file keys, as the wire's Scene."""
    message = scene_pb2.Scene()
    _set_scene_fields(message, scene, "", source)
    return message


def _load_yaml(path: str) -> Any:
    try:
        with open(path, encoding="utf-8") as file:
            return yaml.safe_load(file)
    except OSError as error:
        raise SweepFileError(f"{path}: {error.strerror}") from error
    except yaml.YAMLError as error:
        raise SweepFileError(f"{path}: not YAML: {error}") from error


_SWEEP_KEYS = ("name", "scene", "combination", "axes", "seeds")


def sweep_spec(sweep: Mapping[str, Any], base_directory: str = ".",
               source: str = "sweep") -> service_pb2.SweepSpec:
    """A sweep given as a mapping with a sweep file's keys. `scene` is a scene file's path
    (relative to `base_directory`) or a mapping of its keys; a choice axis may list names."""
    if not isinstance(sweep, Mapping):
        raise SweepFileError(f"{source}: a sweep is a mapping ({', '.join(_SWEEP_KEYS)})")
    unknown = [key for key in sweep if key not in _SWEEP_KEYS]
    if unknown:
        raise SweepFileError(f"{source}: {unknown[0]}: unknown key ({', '.join(_SWEEP_KEYS)})")
    spec = service_pb2.SweepSpec(name=str(sweep.get("name", "")))
    scene = sweep.get("scene")
    if scene is None:
        raise SweepFileError(f"{source}: scene: missing (a scene file or a mapping of its keys)")
    if isinstance(scene, (str, os.PathLike)):
        path = os.path.join(base_directory, scene)
        spec.base.CopyFrom(scene_message(_load_yaml(path), path))
    else:
        spec.base.CopyFrom(scene_message(scene, f"{source}: scene"))
    combination = sweep.get("combination", "grid")
    if combination not in ("grid", "list"):
        raise SweepFileError(f"{source}: combination: {combination!r} is not grid or list")
    spec.combination = service_pb2.GRID if combination == "grid" else service_pb2.LIST
    axes = sweep.get("axes", {}) or {}
    if not isinstance(axes, Mapping):
        raise SweepFileError(f"{source}: axes: expected a mapping of keys to lists of values")
    for key, values in axes.items():
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise SweepFileError(f"{source}: axes.{key}: expected a list of values")
        axis = spec.axes.add(key=str(key))
        for value in map(_number, values):
            if isinstance(value, str):
                axis.names.append(value)
            elif isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SweepFileError(f"{source}: axes.{key}: {value!r} is not a number or a name")
            else:
                axis.values.append(float(value))
    seeds = sweep.get("seeds")
    if seeds is not None:
        if not isinstance(seeds, Mapping) or "until_relative_ci" not in seeds:
            raise SweepFileError(
                f"{source}: seeds: expected {{until_relative_ci: F, min: N, max: N}}; a list of "
                "seeds is an axis (axes.seed)")
        extra = [key for key in seeds if key not in ("until_relative_ci", "min", "max")]
        if extra:
            raise SweepFileError(f"{source}: seeds.{extra[0]}: unknown key (until_relative_ci, min, max)")
        spec.replicates.until_relative_ci95 = float(_number(seeds["until_relative_ci"]))
        # Unset (0): the server's defaults.
        spec.replicates.min_seeds = int(seeds.get("min", 0))
        spec.replicates.max_seeds = int(seeds.get("max", 0))
    return spec


def read_sweep_file(path: str) -> service_pb2.SweepSpec:
    """A sweep file (scenes/*.sweep.yaml) as the wire's SweepSpec."""
    return sweep_spec(_load_yaml(path), os.path.dirname(os.path.abspath(path)), path)
