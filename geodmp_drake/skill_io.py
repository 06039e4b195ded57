"""Saving and loading a fitted skill (:class:`~geodmp_drake.skill.GrindingSkill` or
:class:`~geodmp_drake.time_skill.TimeDmpSkill`) as an ``.npz`` archive: config, primitive weights, the resampled
demonstration, and which kind of skill it is (a file without a kind is a GrindingSkill, as saved before kinds)."""
from __future__ import annotations

import json
from dataclasses import asdict

import numpy as np

from .primitives import AlDmp, ForceRbf, GeoDmp
from .resampling import LengthSamples
from .reversals import Reversal
from .timing import check_pose_fraction

__all__ = ["save_skill", "load_skill"]

_SAMPLES = ("sigma", "position", "quaternion", "force", "t")


def save_skill(skill, path) -> None:
    """Write the fitted ``skill`` to ``path``."""
    skill._require_fit()
    arrays = {"config": np.array(json.dumps(asdict(skill.config))), "kind": np.array(type(skill).__name__)}
    spread = getattr(skill, "spread", None)
    if spread is not None:
        arrays["spread"] = np.array(json.dumps(spread))
    for prefix, state in (("position", skill.position.state_dict()), ("orientation", skill.orientation.state_dict()),
                          ("force", skill.force.state_dict())):
        arrays.update({f"{prefix}.{k}": np.asarray(v) for k, v in state.items()})
    s = skill.samples
    for k in _SAMPLES:
        arrays[f"samples.{k}"] = getattr(s, k)
    arrays["samples.reversals"] = np.array([[r.start, r.slow_start, r.at, r.slow_end, r.end, r.turn_deg]
                                            for r in s.reversals], dtype=float).reshape(-1, 6)
    if s.pose_fraction is not None:
        arrays["samples.pose_fraction"] = s.pose_fraction
    arrays["samples.scalars"] = np.array([s.length, s.arc_length, s.geodesic_length, s.length_scale, s.duration])
    np.savez(path, **arrays)


def load_skill(cls, path):
    """A ``cls`` skill read from ``path``; ValueError naming the file if it is not a complete saved ``cls``."""
    name = cls.__name__
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ValueError(f"path: expected a skill saved by {name}.save, got {str(path)!r}: {exc}") from None
    if not hasattr(data, "files"):  # a plain .npy array, not an .npz archive
        raise ValueError(f"path: {str(path)!r} is not a saved {name} (not an .npz archive)")
    with data:
        if "config" not in data:
            raise ValueError(f"path: {str(path)!r} is not a saved {name} (no 'config')")
        kind = str(data["kind"]) if "kind" in data.files else "GrindingSkill"
        if kind != name:
            raise ValueError(f"path: {str(path)!r} holds a {kind}, expected a {name} (load it with {kind}.load)")
        try:
            config = json.loads(str(data["config"]))
            if name == "GrindingSkill":  # files written before the phase map / the kinks / the reversal term
                config.setdefault("synchronize", False)  # existed were fitted without them
                config.setdefault("kinks", False)
            config.setdefault("reversal_floor", 0.0)
            skill = cls(**config)
            part = {p: {k.split(".", 1)[1]: data[k] for k in data.files if k.startswith(p + ".")}
                    for p in ("position", "orientation", "force", "samples")}
            gains = skill.config.gains
            skill.position = AlDmp.from_state(part["position"], gains)
            skill.orientation = GeoDmp.from_state(part["orientation"], gains)
            skill.force = ForceRbf.from_state(part["force"])
            if hasattr(skill, "spread"):
                skill.spread = json.loads(str(data["spread"])) if "spread" in data.files else None
            sc = part["samples"]["scalars"]
            skill.samples = LengthSamples(
                *(part["samples"][k] for k in _SAMPLES), length=float(sc[0]), arc_length=float(sc[1]),
                geodesic_length=float(sc[2]), length_scale=float(sc[3]), duration=float(sc[4]),
                reversals=tuple(Reversal(*map(float, r)) for r in part["samples"].get("reversals", np.zeros((0, 6)))),
                pose_fraction=part["samples"].get("pose_fraction"))
            if skill.samples.pose_fraction is not None:
                check_pose_fraction(skill.samples.pose_fraction, skill.samples.sigma.shape, "samples.pose_fraction")
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            # a truncated file, a foreign config or a corrupted field: say which file, not a bare KeyError
            raise ValueError(f"path: {str(path)!r} is not a complete {name}: {type(exc).__name__}: {exc}") from None
    skill._default_rollout = None
    return skill
