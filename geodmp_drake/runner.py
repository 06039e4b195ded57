"""The runner: a scenario -> its demonstration (or surface path) and skill -> the diagram -> the simulated logs.

    run = run_scenario(load_scenario("diagrams/chamfer.yaml"))
    run.result.logs, run.diagram.rollout, run.surface      # what geodmp_drake.grinding_metrics and .report read

:func:`demonstration_from_scenario`, :func:`surface_from_scenario` and :func:`skill_from_scenario` are the learning
half alone (the surface coverage passes plan several paths on one encoding).
"""
from __future__ import annotations

from dataclasses import dataclass

from .demonstration import Demonstration, read_csv
from .diagram import GrindingDiagram, build_grinding_diagram
from .live import open_live_meshcat
from .scenario import Scenario
from .simulation import SimulationResult, make_meshcat, simulate
from .skill import GrindingSkill
from .surface import SurfaceModel
from .synthetic import chamfer_demonstration, surface_demonstrations

__all__ = ["GrindingRun", "run_scenario", "demonstration_from_scenario", "surface_from_scenario",
           "skill_from_scenario"]


def demonstration_from_scenario(scenario: Scenario, surface: SurfaceModel | None = None) -> Demonstration:
    """The demonstration the scenario's skill learns.

    * ``synthetic_chamfer``: the synthetic chamfer pass at the workpiece position;
    * with ``surface_path`` (``synthetic_surface`` or a CSV): the path from ``surface_path.start`` to ``.goal`` on the
      surface encoded from the demonstrations (:func:`surface_from_scenario`), timed at ``feed_rate``;
    * else the single demonstration of the CSV file.

    ``surface``: the scenario's surface already encoded (:func:`surface_from_scenario`), to plan several paths on
    one encoding; None encodes it here.
    """
    if scenario.surface_path.given or scenario.demonstration == "synthetic_surface":
        scenario.validate()  # surface_path is required and checked there
        model = surface if surface is not None else surface_from_scenario(scenario)[1]
        return _surface_path(model, scenario)
    if scenario.demonstration == "synthetic_chamfer":
        return chamfer_demonstration(scenario.demo_rate, seed=scenario.demo_seed, origin=scenario.workpiece_position)
    demos = read_csv(scenario.demonstration)
    if len(demos) != 1:
        raise ValueError(f"demonstration: expected one demonstration in {scenario.demonstration}, got {len(demos)} "
                         f"(several demonstrations of a surface need surface_path: {{start: [x, y], goal: [x, y]}})")
    return demos[0]


def surface_from_scenario(scenario: Scenario) -> tuple[list[Demonstration], SurfaceModel]:
    """The demonstrations of a surface scenario and the :class:`~geodmp_drake.surface.SurfaceModel` fitted to them:
    ``synthetic_surface`` = ``surface_model.passes`` raster passes over the panel at ``workpiece_position``
    (``demo_rate``, ``demo_seed``, ``surface_model.edge_margin`` / ``keep_pressure``), else every demonstration of
    the CSV file."""
    enc = scenario.surface_model
    if scenario.demonstration == "synthetic_surface":
        from .removal_sinks import DISC_RADIUS

        demos = surface_demonstrations(enc.passes, scenario.demo_rate, seed=scenario.demo_seed,
                                       panel=scenario.surface_panel, margin_x=enc.edge_margin[0],
                                       margin_y=enc.edge_margin[1],
                                       disc_radius=DISC_RADIUS if enc.keep_pressure else None)
    elif scenario.demonstration == "synthetic_chamfer":
        raise ValueError("demonstration: expected synthetic_surface or a CSV of surface demonstrations for a surface "
                         "encoding, got synthetic_chamfer")
    else:
        demos = read_csv(scenario.demonstration)
    try:
        model = SurfaceModel(grid=tuple(int(n) for n in enc.grid) if enc.grid else "auto", width=enc.width,
                             radius=enc.radius, orientation=scenario.surface_path.orientation).fit(demos)
    except ValueError as exc:
        raise ValueError(f"surface_model: the demonstrations in {scenario.demonstration} cannot be encoded: {exc}") \
            from None
    return demos, model


def _surface_path(model: SurfaceModel, scenario: Scenario) -> Demonstration:
    """``model.path`` between the scenario's surface points; its errors name the scenario fields."""
    sp = scenario.surface_path
    try:
        return model.path(sp.start, sp.goal, feed_rate=scenario.feed_rate)
    except ValueError as exc:
        msg = str(exc)
        for field, name in (("A/B", "surface_path"), ("A", "surface_path.start"), ("B", "surface_path.goal")):
            if msg.startswith(field + ":"):
                raise ValueError(name + msg[len(field):]) from None
        raise ValueError(f"surface_path: {msg}") from None


def skill_from_scenario(scenario: Scenario, surface: SurfaceModel | None = None) -> GrindingSkill:
    """The skill fitted to :func:`demonstration_from_scenario` (``surface``: see there)."""
    return GrindingSkill(scenario.n_basis, length_scale=scenario.length_scale).fit(
        demonstration_from_scenario(scenario, surface))


@dataclass
class GrindingRun:
    """One simulated scenario: the built diagram (its scenario, skill, rollout and loggers), the simulation's logs,
    and for a surface scenario the demonstrations and the encoding the path was planned on."""

    diagram: GrindingDiagram
    result: SimulationResult
    surface: tuple[list[Demonstration], SurfaceModel] | None = None


def run_scenario(scenario: Scenario, *, meshcat: bool = False, record_html: bool | None = None) -> GrindingRun:
    """Learn the scenario's skill, build its diagram and simulate it.

    ``meshcat``: serve the live viewer with its controls (its URL is printed,
    :func:`geodmp_drake.live.open_live_meshcat`; the caller keeps it serving after the run,
    :func:`geodmp_drake.live.serve_until_stopped`); ``record_html``: record the replay (None: the scenario's
    ``visualization.record_html``).
    """
    scenario.validate()
    surface = surface_from_scenario(scenario) if scenario.surface_path.given else None
    skill = skill_from_scenario(scenario, surface[1] if surface else None)
    record = scenario.visualization.record_html if record_html is None else record_html
    live = meshcat or scenario.visualization.meshcat
    if live:
        mc = open_live_meshcat(scenario.simulator_config.target_realtime_rate)
    else:
        mc = make_meshcat() if record else None
    gd = build_grinding_diagram(scenario, skill, meshcat=mc, live_controls=live)
    return GrindingRun(gd, simulate(gd, record=record), surface)
