"""Simulating a built grinding diagram: ``simulate(gd) -> SimulationResult`` (the logs as arrays), and a meshcat.

    result = simulate(gd)                  # gd from geodmp_drake.diagram.build_grinding_diagram
    result.logs["measured_pose"], result.real_time_factor

The simulator is configured from the scenario's ``simulator_config`` (Drake's ``SimulatorConfig``:
``target_realtime_rate``, ...); a run whose phase has not reached the end of the path is extended (see
:func:`simulate`).  A run longer than a few seconds shows a progress bar on the terminal
(:class:`geodmp_drake.progress.SimulationProgress`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from .progress import SimulationProgress

__all__ = ["SimulationResult", "simulate", "planned_duration", "make_meshcat"]


@dataclass
class SimulationResult:
    """Logs as arrays (one entry per logger, shape (T, n), sampled at ``t``; ``contact`` at ``t_contact``), the
    simulated and wall-clock time (the simulator's and the logs' conversion to these arrays) and the real-time
    factor; ``final_sigma`` is the phase's state at the end (the
    phase log lags the state by up to one control period); ``cpu``: the thread CPU time [s] of the same span as
    ``wall`` (``time.thread_time``: what the run cost this process, less sensitive than ``wall`` to other work on a
    shared machine)."""

    logs: dict
    simulated: float
    wall: float
    html: str | None = None
    final_sigma: float = float("nan")
    cpu: float = float("nan")

    @property
    def real_time_factor(self) -> float:
        return self.simulated / self.wall if self.wall > 0 else float("inf")


def planned_duration(gd) -> float:
    """Approach + the path at the commanded feed (offline time parametrization) + settle time."""
    sc = gd.scenario
    if sc.duration > 0.0:
        return sc.duration
    if getattr(gd, "path_time", None) is not None:  # a clock-driven arm
        return gd.grinding_start + gd.path_time + sc.settle_time
    t = gd.skill.phase_times(gd.rollout, sc.feed_rate, sc.max_angular_rate, sc.max_acceleration)
    return gd.grinding_start + float(t[-1]) + sc.settle_time


def simulate(gd, duration: float | None = None, *, record: bool = False,
             max_extension: float = 0.5, hook=None) -> SimulationResult:
    """Simulate from the IK start posture.

    With ``duration=None`` the run lasts :func:`planned_duration`, extended (in steps of 0.5 s, by at most
    ``max_extension`` x the planned time) while the phase has not reached the end: phase stopping makes a
    disturbed run slower than planned.  The run then lasts at least the settle time after the phase ended.
    ``hook``: ``(period [s], callable(root_context))``, called every ``period`` between simulator steps (what
    changes the context from outside the diagram, e.g. workpiece geometry that follows the material removed).
    """
    fixed = duration is not None or gd.scenario.duration > 0.0
    duration = planned_duration(gd) if duration is None else float(duration)
    if not np.isfinite(duration) or duration <= 0.0:
        raise ValueError(f"duration: expected a finite time > 0 s, got {duration}")
    sim = Simulator(gd.diagram)
    ApplySimulatorConfig(gd.scenario.simulator_config, sim)
    ctx = sim.get_mutable_context()
    gd.plant.SetPositions(gd.plant.GetMyMutableContextFromRoot(ctx), gd.station.iiwa, gd.q0)
    if record and gd.meshcat is not None:
        gd.visualizer.StartRecording(set_transforms_while_recording=False)
    sim.Initialize()
    phase = gd.systems["phase"]
    phase_ctx = phase.GetMyContextFromRoot(ctx)
    def sigma() -> float:
        return float(phase.GetOutputPort("phase").Eval(phase_ctx)[0])

    progress = SimulationProgress(duration, sigma)
    if progress.shown:  # a Python call on every step: only when the bar can be drawn
        sim.set_monitor(progress.monitor)
    advance = sim.AdvanceTo if hook is None else _hooked(sim, ctx, *hook)
    t0, c0 = time.perf_counter(), time.thread_time()
    advance(duration)
    if not fixed:
        limit = duration * (1.0 + max_extension)
        while sigma() < 1.0 and ctx.get_time() < limit:
            advance(ctx.get_time() + 0.5)
        if sigma() >= 1.0:
            log = gd.loggers["phase"].FindLog(ctx)
            done = np.flatnonzero(log.data()[0] >= 1.0)
            ended = float(log.sample_times()[done[0]]) if len(done) else ctx.get_time()
            if ended + gd.scenario.settle_time > ctx.get_time():
                advance(ended + gd.scenario.settle_time)
    logs = {}
    for name, lg in gd.loggers.items():
        log = lg.FindLog(ctx)
        logs[name] = log.data().T.copy()
        key = "t_contact" if name == "contact" else "t"
        logs.setdefault(key, log.sample_times().copy())
    for name, convert in (getattr(gd, "log_conversions", None) or {}).items():
        logs[name] = convert(logs[name])  # part of the run: inside the wall time
    wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    progress.close()
    html = None
    if record and gd.meshcat is not None:
        gd.visualizer.StopRecording()
        gd.visualizer.PublishRecording()
        html = gd.meshcat.StaticHtml()
    for name, arr in logs.items():
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"simulation: the log {name!r} holds non-finite values (the controller diverged)")
    return SimulationResult(logs, float(ctx.get_time()), wall, html, sigma(), cpu)


def _hooked(sim, ctx, period: float, fn):
    """``AdvanceTo`` in steps of ``period``, calling ``fn(ctx)`` after each."""
    if not np.isfinite(period) or period <= 0.0:
        raise ValueError(f"hook: expected a period > 0 s, got {period}")

    def advance(t_end: float) -> None:
        while ctx.get_time() < t_end - 1e-9:
            sim.AdvanceTo(min(t_end, ctx.get_time() + period))
            fn(ctx)
    return advance


def make_meshcat(port: int | None = None) -> Meshcat:
    """A Meshcat server on localhost (a free port unless given)."""
    params = MeshcatParams()
    params.host = "localhost"
    if port is not None:
        params.port = port
    return Meshcat(params)
