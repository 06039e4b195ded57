"""SkillRollout: the primitives of a skill integrated once on their phase grid, and read there at any phase.

:class:`~geodmp_drake.skill.GrindingSkill` (phase = pose-path progress ``sigma``) and
:class:`~geodmp_drake.time_skill.TimeDmpSkill` (phase = normalized time) both return one; execution at a feed rate,
or online in a Drake diagram, only maps time to the phase and reads the rollout there.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import quaternion as quat

__all__ = ["SkillRollout", "rollout_skill"]


@dataclass(frozen=True)
class SkillRollout:
    """The three primitives integrated on a uniform ``sigma`` grid (M,).

    position (M, 3), dposition = dp/dsigma, ddposition = d2p/dsigma2; quaternion (M, 4), eta = world-frame
    dq/dsigma (M, 3), deta (M, 3); force (M,).  residual_position [m] and residual_rotation [rad] are what the
    convergence blend removed at the goal.
    """

    sigma: np.ndarray
    position: np.ndarray
    dposition: np.ndarray
    ddposition: np.ndarray
    quaternion: np.ndarray
    eta: np.ndarray
    deta: np.ndarray
    force: np.ndarray
    residual_position: float
    residual_rotation: float

    def __post_init__(self):
        # One packed row per grid point for the scalar lookups of the 1 kHz systems (see at()).
        packed = np.column_stack([self.position, self.dposition, self.ddposition, self.quaternion, self.eta,
                                  self.deta, self.force])
        object.__setattr__(self, "_packed", packed)
        object.__setattr__(self, "_step", float(self.sigma[1] - self.sigma[0]))
        # d(tool axis)/dsigma = eta x z and dp/dsigma, packed for offset_speed_ratio()
        axis_rate = np.cross(self.eta, quat.tool_axis(self.quaternion))
        object.__setattr__(self, "_axis_packed", np.column_stack([self.dposition, axis_rate]))

    def at(self, sigma: float) -> dict:
        """The rollout at one ``sigma`` (clipped to [0, 1]), fast: linear interpolation on the uniform grid and a
        normalized lerp of the quaternion (on one grid step of ~1e-3 rad it differs from slerp by < 1e-9 rad)."""
        u = min(max(float(sigma), 0.0), 1.0) / self._step
        k = min(int(u), len(self.sigma) - 2)
        a = u - k
        row = self._packed[k] + a * (self._packed[k + 1] - self._packed[k])
        q = row[9:13]
        q = q / np.sqrt(q @ q)
        return {"position": row[0:3], "dposition": row[3:6], "ddposition": row[6:9], "quaternion": q,
                "eta": row[13:16], "deta": row[16:19], "force": row[19]}

    def sample(self, sigma) -> dict:
        """Interpolate the rollout at ``sigma`` (clipped to [0, 1]); quaternions by slerp."""
        s = np.clip(np.atleast_1d(np.asarray(sigma, dtype=float)), 0.0, 1.0)
        grid = self.sigma
        k = np.clip(np.searchsorted(grid, s, side="right") - 1, 0, len(grid) - 2)
        a = (s - grid[k]) / (grid[k + 1] - grid[k])

        def lerp(v):
            return v[k] + (a[:, None] if v.ndim == 2 else a) * (v[k + 1] - v[k])

        return {
            "position": lerp(self.position), "dposition": lerp(self.dposition), "ddposition": lerp(self.ddposition),
            "quaternion": quat.slerp(self.quaternion[k], self.quaternion[k + 1], a),
            "eta": lerp(self.eta), "deta": lerp(self.deta), "force": lerp(self.force),
        }

    def tracking_error(self, sigma: float, position: np.ndarray, quaternion: np.ndarray,
                       length_scale: float) -> float:
        """How far a measured tool pose is behind (> 0) or ahead of (< 0) the rollout at ``sigma`` [m].

        With ``lag`` the position error along the path tangent (> 0: the tool is behind its command) and ``theta``
        the orientation error: ``sqrt(lag^2 + (l theta)^2)`` while the tool is behind along the path, and
        ``l theta - lead`` (``lead = -lag``) while it is ahead: the lead offsets the orientation lag, so the value
        passes through 0 continuously (a switch between the two measures made the phase rate jump).  Sideways and
        tool-axis errors are the controller's business (a tilted tool pressing on a bevel sits a little sideways of
        the mid-line); they do not desynchronize the primitives."""
        s = self.at(sigma)
        tangent = s["dposition"]
        n = float(np.sqrt(tangent @ tangent))
        e = s["position"] - np.asarray(position, dtype=float)
        along = float(e @ tangent) / n if n > 1e-9 else 0.0
        d = min(abs(float(np.dot(quaternion, s["quaternion"]))), 1.0)  # |cos(theta / 2)| of unit quaternions
        rotation = length_scale * 2.0 * math.acos(d)
        return math.hypot(along, rotation) if along >= 0.0 else rotation + along

    def offset_speed_ratio(self, sigma: float, offset: float, limit: float = 0.1) -> float:
        """``|dp/dsigma| / |d(p + offset z)/dsigma|`` at ``sigma``: how much faster (> 1) the phase must run for a
        tool that sits ``offset`` [m] along its own axis ``z`` from the commanded position to move at the command's
        speed.

        Force control along the tool axis sets that offset, not the command, and where the tool axis turns with
        the path (a tilted tool going round a curve) the tool point runs on a parallel curve, shorter or longer
        than the commanded one.  Clipped to ``1 -+ limit``; 1 where the command does not translate.
        """
        if not math.isfinite(offset):
            raise ValueError(f"offset: expected a finite distance [m], got {offset}")
        u = min(max(float(sigma), 0.0), 1.0) / self._step
        k = min(int(u), len(self.sigma) - 2)
        a = u - k
        r0, r1 = self._axis_packed[k].tolist(), self._axis_packed[k + 1].tolist()
        row = [r0[i] + a * (r1[i] - r0[i]) for i in range(6)]
        d2 = row[0] * row[0] + row[1] * row[1] + row[2] * row[2]
        if d2 < 1e-18:
            return 1.0
        t = [row[i] + offset * row[3 + i] for i in range(3)]
        t2 = t[0] * t[0] + t[1] * t[1] + t[2] * t[2]
        ratio = math.sqrt(d2 / t2) if t2 > 0.0 else 1.0 + limit
        return min(max(ratio, 1.0 - limit), 1.0 + limit)

    @property
    def translation_rate(self) -> np.ndarray:
        """|dp/dsigma| [m] along the grid, at least the chord rate of either adjacent grid step.

        The tool moves along the chords (the rollout is read by linear interpolation), and the integrator's
        ``dp/dsigma`` at a node can be a few per cent below its chords, so a phase rate that bounds the speed at
        the nodes alone would overshoot the feed rate between them.
        """
        return _with_chords(np.linalg.norm(self.dposition, axis=1),
                            np.linalg.norm(np.diff(self.position, axis=0), axis=1) / np.diff(self.sigma))

    @property
    def rotation_rate(self) -> np.ndarray:
        """|dtheta/dsigma| [rad] along the grid, at least the chord rate of either adjacent step (see above)."""
        return _with_chords(np.linalg.norm(self.eta, axis=1),
                            quat.distance(self.quaternion[1:], self.quaternion[:-1]) / np.diff(self.sigma))


def _with_chords(node: np.ndarray, chord: np.ndarray) -> np.ndarray:
    out = node.copy()
    out[:-1] = np.maximum(out[:-1], chord)
    out[1:] = np.maximum(out[1:], chord)
    return out


def _phase_at(t: np.ndarray, ts: np.ndarray, sigma: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """``sigma(t)`` for a phase that reaches ``sigma[k]`` at ``ts[k]`` with rate ``rate[k]``, accelerating uniformly
    within each step (how :func:`~geodmp_drake.timing.time_parametrize` integrates it), so the phase rate is
    continuous in time and starts and ends at rest instead of jumping to the first step's mean rate."""
    k = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 2)
    span = ts[k + 1] - ts[k]
    tau = np.clip(t - ts[k], 0.0, span)
    acc = (rate[k + 1] - rate[k]) / span
    return np.clip(sigma[k] + rate[k] * tau + 0.5 * acc * tau * tau, sigma[k], sigma[k + 1])


def rollout_skill(skill, start=None, goal=None) -> SkillRollout:
    """Integrate a fitted skill's primitives once on its ``samples.sigma`` grid (the shared phase of
    :class:`~geodmp_drake.skill.GrindingSkill`, normalized time of :class:`~geodmp_drake.time_skill.TimeDmpSkill`);
    ``start``/``goal`` = (position, quaternion) pairs, None = the learned ones.  The default rollout is cached on
    the skill (``skill._default_rollout``)."""
    from .skill import _pose

    skill._require_fit()
    (p0, q0), (pg, qg) = _pose(start, "start"), _pose(goal, "goal")
    default = all(v is None for v in (p0, q0, pg, qg))
    if default and skill._default_rollout is not None:
        return skill._default_rollout
    grid = skill.samples.sigma
    c = skill.config.converge
    y, dy, ddy, rp = skill.position.rollout(grid, p0, pg, converge=c)
    q, eta, deta, rq = skill.orientation.rollout(grid, q0, qg, converge=c)
    if not all(np.all(np.isfinite(v)) for v in (y, dy, ddy, q, eta, deta)):
        raise ValueError("start/goal: the primitives diverged for this start and goal (non-finite rollout)")
    out = SkillRollout(grid, y, dy, ddy, q, eta, deta, skill.force(grid), float(np.linalg.norm(rp)),
                       float(np.linalg.norm(rq)))
    phase_map = getattr(skill, "phase_map", None)  # GrindingSkill: orientation and force where the position is
    sync = phase_map((y, q) if default else None) if phase_map is not None else None
    if sync is not None:
        out = sync.apply(out)
    if default:
        skill._default_rollout = out
    return out
