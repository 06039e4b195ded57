"""A sweep file (SWEEP.yaml): a base scenario and the values to vary, checked before any run.

    spec = load_sweep("diagrams/robustness.yaml")
    for run in spec.runs: run.id, run.values, run.scenario, run.scenario_yaml

SWEEP.yaml::

    base: chamfer.yaml            # a scenario file, relative to SWEEP.yaml
    grid:                         # the product of these lists (scenario keys, dotted for nested ones;
      feed_rate: [0.015, 0.03]    #   a list-valued key takes a list of lists)
      force_scale: [0.8, 1.2]
    random:                       # optional: `samples` draws, uniform in each range, seeded
      samples: 0
      seed: 0
      ranges: {}                  # key: [low, high]; a list-valued key: one [low, high] per element
    set: {}                       # optional: keys set in every run (e.g. duration: 2.0)
    replay: false                 # optional: record each run's replay.html (slower, several MB per run)
    plot: [force_rms_error_pct]   # optional: the metrics of the summary plot
    success: {}                   # optional: metric: {min: V} / {max: V} / true|false; adds a `success` column

Every run is the product of the grid with the random samples (each grid point with each sample).  The file is
read with Drake's YAML reader, so Drake's tags (``!Rpy``, ``!Transform``) work as in a scenario file.  A key that is
not a scenario field, a value the scenario's typed loader refuses (Drake's ``yaml_load_typed``, the same as for a
scenario file), a value :meth:`Scenario.validate` refuses, an empty grid: a ``ValueError`` naming the key, raised
while loading, before anything runs.
"""
from __future__ import annotations

import dataclasses as dc
import hashlib
import itertools
import numbers
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump, yaml_dump_typed, yaml_load_data, yaml_load_file, yaml_load_typed

from .scenario import Scenario, load_scenario

__all__ = ["SweepSpec", "SweepRun", "load_sweep", "apply_overrides", "scenario_to_yaml", "scenario_from_yaml",
           "DEFAULT_PLOT"]

TOP_KEYS = ("base", "grid", "random", "set", "replay", "plot", "success")
RANDOM_KEYS = ("samples", "seed", "ranges")
DEFAULT_PLOT = ("force_rms_error_pct", "contact_fraction", "tangential_error_max_mm")


@dc.dataclass
class SweepRun:
    """One run of a sweep: its id (the run folder's name), the varied values (dotted key -> value), the scenario
    and its canonical YAML text and that text's hash."""

    id: str
    values: dict
    scenario: Scenario
    scenario_yaml: str
    scenario_hash: str


@dc.dataclass
class SweepSpec:
    """A loaded sweep: the base scenario file, the varied keys, the runs, and the options of the file."""

    path: Path
    base: Path
    varied: list
    runs: list
    replay: bool = False
    plot: tuple = DEFAULT_PLOT
    success: dict = dc.field(default_factory=dict)


def scenario_to_yaml(scenario: Scenario) -> str:
    """The canonical YAML text of a scenario (every field): what travels to a worker and what is hashed."""
    return yaml_dump_typed(scenario)


def scenario_from_yaml(text: str) -> Scenario:
    """The scenario of :func:`scenario_to_yaml` text, validated."""
    return yaml_load_typed(schema=Scenario, data=text, defaults=Scenario()).validate()


def _plain(value):
    """numpy scalars and arrays -> Python floats and lists (what YAML can write)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _tagged(key: str, value):
    """A Transform written as a plain mapping for ``workpiece_error`` gets the ``!Transform`` tag the typed loader
    needs to choose it over ``[x, y, z]`` (as :func:`geodmp_drake.scenario.load_scenario` does for a file)."""
    if key == "workpiece_error" and isinstance(value, dict) and "_tag" not in value:
        return {**value, "_tag": "!Transform"}
    return value


def apply_overrides(base: Scenario, overrides: dict, *, where: str = "") -> Scenario:
    """A copy of ``base`` with the dotted keys of ``overrides`` set; raises ValueError naming the key (prefixed by
    ``where``) for an unknown key or a value of the wrong type.

    The keys are set in the base's canonical YAML data (every field, Drake's variants tagged, e.g.
    ``workpiece_error.rotation.deg`` of a ``!Transform`` workpiece error) and the result goes through the
    scenario's typed loader, which checks every type."""
    text = scenario_to_yaml(base)
    data = yaml_load_data(text)
    for key, value in overrides.items():
        parent, leaf = _walk(data, key, where)
        parent[leaf] = _tagged(key, _plain(value))
    try:  # all keys at once: one typed load (a sweep of many runs loads one scenario per run)
        return yaml_load_typed(schema=Scenario, data=yaml_dump(data), defaults=Scenario())
    except Exception:  # Drake raises RuntimeError / ValueError / TypeError with its own message
        pass
    data = yaml_load_data(text)  # one key at a time, to name the first one that does not load
    for key, value in overrides.items():
        parent, leaf = _walk(data, key, where)
        current = parent[leaf]
        parent[leaf] = _tagged(key, _plain(value))
        try:
            yaml_load_typed(schema=Scenario, data=yaml_dump(data), defaults=Scenario())
        except Exception as exc:
            like = f"a value like {current!r}" if not isinstance(current, dict) else "a mapping of its fields"
            raise ValueError(f"{where}{key}: expected {like}, got {value!r} ({exc})") from None
    raise ValueError(f"{where}: the overrides {sorted(overrides)} load one at a time but not together")


def _walk(data: dict, key: str, where: str):
    """(the mapping that holds the key's last part, that part) in the scenario's data; ValueError naming the key."""
    if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
        raise ValueError(f"{where}{key!r}: expected a scenario key (e.g. feed_rate, approach.close_time), got {key!r}")
    node, path = data, []
    for part in key.split("."):
        if not isinstance(node, dict):
            raise ValueError(f"{where}{key}: expected a scenario key, but {'.'.join(path)} is a value "
                             f"({node!r}), not a group of fields")
        names = [k for k in node if k != "_tag"]
        if part not in names:
            scope = ".".join(path) or "the scenario"
            raise ValueError(f"{where}{key}: expected a field of {scope} ({', '.join(names)}), got {part!r}")
        parent, node = node, node[part]
        path.append(part)
    return parent, part


def _check_key(base: Scenario, key: str, where: str):
    """The dotted key names a field of the scenario; returns the base's value there (plain data)."""
    parent, leaf = _walk(yaml_load_data(scenario_to_yaml(base)), key, where)
    return parent[leaf]


def _mapping(value, name: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"{name}: expected a mapping of scenario keys, got {value!r}")
    return value


def _int(value, name: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ValueError(f"{name}: expected an integer >= {low}, got {value!r}")
    return int(value)


def _ranges(ranges: dict, base: Scenario) -> dict:
    """key -> (low, high) arrays of the same shape as the key's value (a scalar or a list)."""
    out = {}
    for key, rng in ranges.items():
        name = f"random.ranges.{key}"
        _check_key(base, key, "random.ranges.")
        arr = np.asarray(rng, dtype=object)
        try:
            lohi = np.array(rng, dtype=float)
        except (TypeError, ValueError):
            lohi = None
        if lohi is None or arr.ndim not in (1, 2) or lohi.shape[-1] != 2 or not np.all(np.isfinite(lohi)):
            raise ValueError(f"{name}: expected [low, high] (or one [low, high] per element of a list-valued key), "
                             f"got {rng!r}")
        if np.any(lohi[..., 1] < lohi[..., 0]):
            raise ValueError(f"{name}: expected low <= high, got {rng!r}")
        mid = 0.5 * (lohi[..., 0] + lohi[..., 1])
        apply_overrides(base, {key: mid.tolist() if lohi.ndim == 2 else float(mid)}, where="random.ranges.")
        out[key] = lohi
    return out


def _draws(ranges: dict, samples: int, seed: int) -> list[dict]:
    """``samples`` dicts key -> value, uniform in each range; sample-major, keys in file order, so the first k
    samples do not change when more are asked for."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(samples):
        draw = {}
        for key, lohi in ranges.items():
            pairs = lohi.reshape(-1, 2)
            # A [v, v] range holds v and draws nothing: holding an element does not move the other draws.
            v = [float(lo) if lo == hi else float(rng.uniform(lo, hi)) for lo, hi in pairs]
            draw[key] = v if lohi.ndim == 2 else v[0]
        out.append(draw)
    return out


def _success(spec: dict) -> dict:
    """metric -> ('min', v) / ('max', v) / ('is', bool)."""
    out = {}
    for metric, rule in spec.items():
        name = f"success.{metric}"
        if isinstance(rule, bool):
            out[metric] = ("is", rule)
        elif isinstance(rule, dict) and len(rule) == 1 and next(iter(rule)) in ("min", "max") \
                and isinstance(next(iter(rule.values())), numbers.Real) \
                and not isinstance(next(iter(rule.values())), bool):
            (op, v), = rule.items()
            out[metric] = (op, float(v))
        else:
            raise ValueError(f"{name}: expected {{min: V}}, {{max: V}}, true or false, got {rule!r}")
    return out


def load_sweep(path) -> SweepSpec:
    """Load and check a SWEEP.yaml (see the module docstring); errors name the file and the key."""
    path = Path(path)
    try:
        return _load(path)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def _load(path: Path) -> SweepSpec:
    if not path.is_file():
        raise ValueError(f"expected an existing sweep YAML file, got {str(path)!r}")
    try:
        doc = yaml_load_file(str(path))  # Drake's reader: tags (!Rpy, !Transform) kept as `_tag`
    except Exception as exc:
        raise ValueError(f"not valid YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise ValueError(f"expected a mapping with {', '.join(TOP_KEYS)}, got {doc!r}")
    unknown = [k for k in doc if k not in TOP_KEYS]
    if unknown:
        raise ValueError(f"{unknown[0]}: expected one of {', '.join(TOP_KEYS)}, got {unknown[0]!r}")
    if not isinstance(doc.get("base"), str):
        raise ValueError(f"base: expected the path of a scenario YAML (relative to the sweep file), "
                         f"got {doc.get('base')!r}")
    base_path = (path.parent / doc["base"]).resolve()
    try:
        base = load_scenario(base_path)
    except ValueError as exc:
        raise ValueError(f"base: {exc}") from None
    fixed = _mapping(doc.get("set"), "set")
    if fixed:
        base = apply_overrides(base, fixed, where="set.")
        try:
            base.validate()
        except ValueError as exc:
            raise ValueError(f"set: {exc}") from None
    grid = _mapping(doc.get("grid"), "grid")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"grid.{key}: expected a non-empty list of values, got {values!r}")
        for v in values:
            apply_overrides(base, {key: v}, where="grid.")
    rnd = _mapping(doc.get("random"), "random")
    bad = [k for k in rnd if k not in RANDOM_KEYS]
    if bad:
        raise ValueError(f"random.{bad[0]}: expected one of {', '.join(RANDOM_KEYS)}")
    samples = _int(rnd.get("samples", 0), "random.samples", 0)
    seed = _int(rnd.get("seed", 0), "random.seed", 0)
    ranges = _ranges(_mapping(rnd.get("ranges"), "random.ranges"), base)
    both = [k for k in ranges if k in grid]
    if both:
        raise ValueError(f"random.ranges.{both[0]}: expected a key not also in grid, got it in both")
    if ranges and samples == 0:
        raise ValueError(f"random.samples: expected > 0 with random.ranges given ({', '.join(ranges)}), got 0")
    if samples and not ranges:
        raise ValueError(f"random.ranges: expected at least one key with random.samples = {samples}, got none")
    if not grid and not samples:
        raise ValueError("grid: expected at least one key with a list of values (or random samples), got an "
                         "empty grid")
    replay = doc.get("replay", False)
    if not isinstance(replay, bool):
        raise ValueError(f"replay: expected true or false, got {replay!r}")
    plot = doc.get("plot", list(DEFAULT_PLOT))
    if not isinstance(plot, list) or not plot or not all(isinstance(m, str) for m in plot):
        raise ValueError(f"plot: expected a non-empty list of metric names, got {plot!r}")
    success = _success(_mapping(doc.get("success"), "success"))

    points = [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())] if grid else [{}]
    draws = _draws(ranges, samples, seed) if samples else [{}]
    combos = [{**p, **d} for p in points for d in draws]
    width = max(3, len(str(len(combos) - 1)))
    runs = []
    for i, values in enumerate(combos):
        rid = f"{i:0{width}d}"
        scenario = apply_overrides(base, values)
        try:
            scenario.validate()
        except ValueError as exc:
            raise ValueError(f"run {rid} ({_describe(values)}): {exc}") from None
        text = scenario_to_yaml(scenario)
        runs.append(SweepRun(rid, values, scenario, text, hashlib.sha256(text.encode()).hexdigest()[:16]))
    return SweepSpec(path, base_path, list(grid) + list(ranges), runs, replay, tuple(plot), success)


def _describe(values: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in values.items())
