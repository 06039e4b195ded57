"""The scenario's fields for a workpiece that is not where the model says and for the primitives' online inputs:
:class:`Relocalize` (a measurement of the real part during the run), :class:`GoalChange` (a new goal during the
run), :func:`workpiece_error_transform` (``workpiece_error`` as ``[x, y, z]`` or Drake's schema Transform) and the
YAML pre-pass that lets a Transform be written without its tag.  Part of :mod:`geodmp_drake.scenario`'s schema.

(No ``from __future__ import annotations`` here: Drake's loader reads the field types at run time.)
"""

import dataclasses as dc
from pathlib import Path

import numpy as np
from pydrake.common.schema import Transform
from pydrake.common.yaml import yaml_dump, yaml_load_file
from pydrake.math import RigidTransform

__all__ = ["Relocalize", "GoalChange", "workpiece_error_transform"]


@dc.dataclass
class Relocalize:
    """Re-localization of the workpiece during the run (:class:`geodmp_drake.systems.workpiece_probe.WorkpieceProbe`):
    at time ``at`` [s] (< 0: never) a probe measures the real workpiece pose (``workpiece_position`` moved by
    ``workpiece_error``) with seeded Gaussian noise of ``noise`` [m] per axis on the translation and
    ``noise / 0.1 m`` [rad] per axis on the rotation (``seed``), and sends it to the primitives' ``task_frame``
    input: the remaining path moves rigidly onto the measured part, blended in over ``blend_time`` [s] (the blend's
    motion along the tool axis disturbs the force control while it lasts, the more the shorter it is).
    A measured pose more than ``max_shift`` [m] or ``max_rotation`` [rad] from the modelled one (or from the
    previous measurement) is refused as a bad measurement (logged; the path stays where it was).  Measure before
    the tool touches the part (``at`` + ``blend_time`` before the approach's first contact, about 1.5 s with the
    bundled approach): a tool that has already slid off an edge is not brought back by the moved path (README,
    the robustness studies)."""

    at: float = -1.0
    noise: float = 0.0
    seed: int = 0
    blend_time: float = 1.0
    max_shift: float = 0.01
    max_rotation: float = 0.05

    @property
    def given(self) -> bool:
        return self.at >= 0.0

    def validate(self) -> None:
        for name in ("noise", "blend_time", "max_shift", "max_rotation"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0.0:
                raise ValueError(f"relocalize.{name}: expected a finite value >= 0, got {v}")
        if not np.isfinite(self.at):
            raise ValueError(f"relocalize.at: expected a finite time [s] (< 0: no re-localization), got {self.at}")


@dc.dataclass
class GoalChange:
    """A new goal sent to the primitives' ``goal`` input at time ``at`` [s] (< 0: never): the end position moved
    by ``offset`` [m] (world axes), the end orientation turned by ``rotation`` [rad] (rotation vector, world axes)
    and the force multiplied by ``force_scale`` (blended in over ``blend_time`` [s]).  A goal more than
    ``max_jump`` [m] (or ``max_jump / 0.1 m`` rad) from the current one is refused (logged; the goal is kept)."""

    at: float = -1.0
    offset: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rotation: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    force_scale: float = 1.0
    blend_time: float = 0.5
    max_jump: float = 0.01

    @property
    def given(self) -> bool:
        return self.at >= 0.0

    def validate(self) -> None:
        for name in ("offset", "rotation"):
            v = getattr(self, name)
            if len(v) != 3 or not np.all(np.isfinite(v)):
                raise ValueError(f"goal_change.{name}: expected 3 finite numbers, got {v}")
        for name in ("force_scale", "blend_time", "max_jump"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0.0:
                raise ValueError(f"goal_change.{name}: expected a finite value >= 0, got {v}")
        if not np.isfinite(self.at):
            raise ValueError(f"goal_change.at: expected a finite time [s] (< 0: no goal change), got {self.at}")


def workpiece_error_transform(v) -> RigidTransform:
    """A scenario's ``workpiece_error`` (``[x, y, z]`` or a schema Transform) as a RigidTransform (world axes,
    about the workpiece frame's origin); raises ValueError naming the field."""
    if isinstance(v, Transform):
        if v.base_frame:
            raise ValueError(f"workpiece_error.base_frame: expected none (world axes), got {v.base_frame!r}")
        if not v.IsDeterministic():
            raise ValueError("workpiece_error.rotation: expected a fixed rotation (!Rpy or !AngleAxis), got a "
                             "random one")
        X = v.GetDeterministicValue()
        if not np.all(np.isfinite(X.GetAsMatrix4())):
            raise ValueError(f"workpiece_error: expected finite values, got {X}")
        return X
    if len(v) != 3 or not np.all(np.isfinite(v)):
        raise ValueError(f"workpiece_error: expected 3 finite numbers [m] or a Transform, got {v}")
    return RigidTransform(np.asarray(v, dtype=float))


def _yaml_source(path: Path) -> dict:
    """``filename=path``, or, when ``workpiece_error`` is an untagged mapping (a Transform written as in Drake's
    scenario files, ``{translation: ..., rotation: !Rpy {...}}``), the file's data with the ``!Transform`` tag the
    typed loader needs to choose that alternative over ``[x, y, z]``."""
    data = yaml_load_file(str(path))
    err = data.get("workpiece_error") if isinstance(data, dict) else None
    if isinstance(err, dict) and "_tag" not in err:
        err["_tag"] = "!Transform"
        return {"data": yaml_dump(data)}
    return {"filename": str(path)}
