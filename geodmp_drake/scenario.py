"""The schema of a grinding scenario YAML, loaded with Drake's ``yaml_load_typed``.

(No ``from __future__ import annotations`` here: Drake's loader reads the field types at run time.)

Every field is documented here (the one schema, which is why this file runs over 300 lines; the model-error and
online-input fields are in :mod:`geodmp_drake.scenario_online`); a file only lists what it changes from these
defaults.  A misspelled key or a
value of the wrong type is refused by Drake's YAML loader, and :func:`load_scenario` adds the file name.

Example (``diagrams/chamfer.yaml``)::

    demonstration: synthetic_chamfer
    feed_rate: 0.02
    plant_config: {time_step: 0.001, contact_model: hydroelastic_with_fallback,
                   discrete_contact_approximation: lagged, use_sampled_output_ports: false}

Surface grinding (``diagrams/surface.yaml``): the demonstrations encode the surface and the path between two of its
points is what the skill learns::

    demonstration: synthetic_surface
    tool: disc
    workpiece: panel
    workpiece_position: [0.55, 0.0, -0.10]
    surface_path: {start: [0.49, -0.04], goal: [0.61, 0.04]}
"""

import dataclasses as dc
import typing
from pathlib import Path

import numpy as np
from pydrake.common.schema import Transform
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from .impedance import ImpedanceGains
from .orientation_field import ORIENTATIONS as SURFACE_ORIENTATIONS
from .scenario_online import GoalChange, Relocalize, _yaml_source, workpiece_error_transform
from .station import default_plant_config
from .synthetic import DEFAULT_CHAMFER_POSE, RASTER_MARGINS, FreeformPanel

__all__ = ["Scenario", "ImpedanceGains", "Approach", "Push", "Visualization", "SurfacePath", "SurfaceEncoding",
           "Relocalize", "GoalChange", "Removal", "ORIENTATIONS", "SYNTHETIC_DEMONSTRATIONS", "load_scenario",
           "default_plant_config"]

# Values of ``Scenario.orientation`` (see :mod:`geodmp_drake.arms`).
ORIENTATIONS = ("geo", "quat", "time")

# Values of ``Scenario.demonstration`` that are generated (anything else is a CSV path).
SYNTHETIC_DEMONSTRATIONS = ("synthetic_chamfer", "synthetic_surface")


@dc.dataclass
class Approach:
    """How the tool gets to the start of the path (see ``ApproachSupervisor``): it holds ``offset`` [m] behind the
    start pose along the tool axis for ``hold_time`` [s] (the simulation starts there), closes in over
    ``close_time`` [s] to ``preload_depth`` [m] into the surface, the normal force ramps up over
    ``force_ramp_time`` [s]; then the phase starts."""

    offset: float = 0.01
    hold_time: float = 0.2
    close_time: float = 1.0
    force_ramp_time: float = 0.5
    preload_depth: float = 3e-4


@dc.dataclass
class Push:
    """An external force [N] on the tool (world frame) from ``start`` [s] for ``duration`` [s] (a fault test)."""

    start: float = 0.0
    duration: float = 0.0
    force: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])


@dc.dataclass
class Visualization:
    """meshcat: open a live viewer; record_html: save ``replay.html`` (self-contained); publish_period [s].

    Drake's own ``VisualizationConfig`` / ``ApplyVisualizationConfig`` was looked at and does not fit: it has no
    replay recording (``record_html``) and no live switch, it always adds LCM publishers (DrakeVisualizer and contact
    results on an LCM bus, which nothing here listens to), and its ContactVisualizer keeps the default 10 N per metre
    (a grinding force's arrow would be many times the workpiece's size).  What is drawn is
    :func:`geodmp_drake.viewer.add_viewer`'s job."""

    meshcat: bool = False
    record_html: bool = True
    publish_period: float = 1.0 / 32.0


@dc.dataclass
class SurfacePath:
    """The grinding path on an encoded surface: from ``start`` to ``goal``, each ``[x, y]`` in the world (robot base)
    frame [m]; the path's plan view is the straight line between them, lifted onto the encoded surface
    (:meth:`geodmp_drake.surface.SurfaceModel.path`).  Both empty (the default) = no surface path.  Both points must
    lie inside the area the demonstrations cover (for ``synthetic_surface``: on the panel).  ``orientation``: the
    path's orientation field, ``mean`` (the paper's eq. 7, default), ``normal`` (the tool axis from the encoded
    normal with the demonstrated tilt and heading relative to it) or ``square`` (the tool axis on the encoded normal,
    the demonstrated heading); see :mod:`geodmp_drake.orientation_field`."""

    start: list[float] = dc.field(default_factory=list)
    goal: list[float] = dc.field(default_factory=list)
    orientation: str = "mean"

    @property
    def given(self) -> bool:
        return bool(self.start) or bool(self.goal)


@dc.dataclass
class SurfaceEncoding:
    """How the demonstrations of a surface scenario are encoded (:class:`geodmp_drake.surface.SurfaceModel`):
    ``grid`` kernel centres per axis ``[n_x, n_y]`` (``[]``: chosen from the demonstrations, ``grid="auto"``),
    ``width`` kernel width in centre spacings, ``radius`` [m] of the orientation mean; ``passes`` is the number of
    raster passes of ``synthetic_surface`` (:func:`geodmp_drake.synthetic.surface_demonstrations`), ``edge_margin``
    ``[x, y]`` [m] their distance from the panel's edges (negative: run that far past them, down to minus the
    disc's radius, which needs ``keep_pressure``) and ``keep_pressure`` whether the operator eases the force where
    the disc overhangs an edge, keeping the pressure (:mod:`geodmp_drake.synthetic_overhang`; the ``disc`` tool)."""

    grid: list[int] = dc.field(default_factory=lambda: [16, 12])
    width: float = 1.5
    radius: float = 0.02
    passes: int = 10
    edge_margin: list[float] = dc.field(default_factory=lambda: list(RASTER_MARGINS))
    keep_pressure: bool = False


@dc.dataclass
class Removal:
    """Material removal by Preston's law (:mod:`geodmp_drake.removal`; off unless ``enabled``).  The values are
    fixed before any experiment is run; each default's source:

    enabled : grind the workpiece (a ``MaterialRemoval`` system reads the tool's hydroelastic contact).
    spindle_speed [rev/min] : 30000, a pneumatic pencil grinder with a 6 mm carbide burr in aluminium (burr makers'
        speed tables put 6 mm burrs in aluminium at about 20000-35000 rev/min; the paper gives no speed).
    k_p [1/Pa = m^2/N] : Preston coefficient of the workpiece, 3.0e-10 for 6061 aluminium under a carbide burr:
        the cutting power mu F v over the specific cutting energy e_c removes ``(mu / e_c) F v`` per second, so
        ``k_p = mu / e_c`` with mu = 0.3 (the tool models' friction coefficient, the tangential-to-normal force
        ratio) and e_c = 1.0 J/mm^3 (specific cutting energy of aluminium alloys, 0.4-1.1 J/mm^3 in Kalpakjian &
        Schmid, *Manufacturing Engineering and Technology*, table of specific energies in cutting; the upper end
        for the burr's negative rake).
    resolution [m] : 5e-4, station spacing along an edge (or cell size of a surface's map); at most half the
        tool's contact patch (the burr's 3 mm radius), checked before anything is simulated.
    period [s] : 0 = the control period: removal steps integrate the contact with a zero-order hold.
    follow : True: the contact follows the ground edge (the workpiece's collision geometry is moved to the ground
        depth under the tool, see :mod:`geodmp_drake.experiments.edge_follower`).
    follow_tolerance [m] : 2e-5, the change of ground depth under the tool that moves the geometry.
    coating_layers, coating_left, coating_right [m], coating_k_p [1/Pa], substrate_k_p [1/Pa] : the coating of
        the panel (layer-aware removal on a map, :mod:`geodmp_drake.coating_contact`), top layer first, its
        thickness on the left half (x below the panel's centre) and on the right.  Thicknesses: the paper's
        section IV.B (2 mm of paint on the left, 1 mm on the right, over about 2.5 mm of putty).  k_p: there is no
        published Preston coefficient for the paper's paint and 400-grit disc, so the paint's is the process plan's:
        the dose the fine passes deliver per unit area removes the left half's 2 mm once, with a 25 % margin.  A
        pass of the 30 mm disc pressed with 20 N, pressure spread over its face (mean sliding speed omega 2R/3 at
        10000 rev/min), fed at 20 mm/s, doses its 60 mm wide footprint with ``F omega / (3 v_feed)`` = 3.5e5 Pa m;
        the a passes (14.5 mm apart) and the b passes (26 mm) cover each point 4.13 + 2.30 times, so
        ``k_p = 1.25 x 2e-3 / (6.43 x 3.5e5) = 1.1e-9`` (``bench/coating_study.py``'s ``plan_k_p``; before the
        layer-aware removal it was 6.0e-9, one pass clearing the paint along its centre line, which over-doses
        every point of the plan 6.4 times).  The putty's is 5x smaller (2.2e-10; an assumption: the filler is
        harder to sand than the paint), the panel's 0 (not reached).
    coating_stiffness [Pa/m] : the disc pad's elastic foundation on the coating
        (:mod:`geodmp_drake.coating_contact`: the pressure follows the coating that remains), 2e6: a soft interface
        pad, chosen so the flat 60 mm disc conforms to the panel's curvature: the sag over its radius, ``kappa
        R^2 / 2`` = 3.5 mm at the panel's 7.9 1/m, carried at the working pressure F / A = 4-7 kPa needs
        ``K <= p / sag`` = 1.2e6-2e6 Pa/m (10 mm of foam of 20 kPa compressive modulus; a stated assumption, no
        pad is specified in the paper).  The disc model's own contact (5e5 Pa over 5 mm, 1e8 Pa/m) conforms only
        70 um: on this panel it rides on its rim in the concave area and on the bump's top.
    """

    enabled: bool = False
    spindle_speed: float = 30000.0
    k_p: float = 3.0e-10
    resolution: float = 5e-4
    period: float = 0.0
    follow: bool = True
    follow_tolerance: float = 2e-5
    coating_layers: list[str] = dc.field(default_factory=lambda: ["paint", "putty"])
    coating_left: list[float] = dc.field(default_factory=lambda: [0.002, 0.0025])
    coating_right: list[float] = dc.field(default_factory=lambda: [0.001, 0.0025])
    coating_k_p: list[float] = dc.field(default_factory=lambda: [1.1e-9, 2.2e-10])
    substrate_k_p: float = 0.0
    coating_stiffness: float = 2.0e6

    def validate(self) -> None:
        from .removal import check_k_p, check_positive
        check_positive(self.spindle_speed, "removal.spindle_speed", "rev/min", allow_zero=True)
        check_k_p(self.k_p, "removal.k_p")
        check_positive(self.resolution, "removal.resolution", "m")
        check_positive(self.period, "removal.period", "s", allow_zero=True)
        check_positive(self.follow_tolerance, "removal.follow_tolerance", "m")
        check_positive(self.coating_stiffness, "removal.coating_stiffness", "Pa/m")
        n = len(self.coating_layers)
        for name in ("coating_left", "coating_right", "coating_k_p"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"removal.{name}: expected one value per layer of removal.coating_layers "
                                 f"({n}), got {getattr(self, name)}")
        self.coating_stack(np.array([True, False]))  # both halves

    def coating_stack(self, left) -> "object":
        """The panel's :class:`geodmp_drake.removal.CoatingStack`; ``left`` (bool array or scalar) selects each
        cell's half (validates thicknesses and k_p, naming the field)."""
        from .removal import CoatingStack
        thick = tuple(np.where(left, a, b) for a, b in zip(self.coating_left, self.coating_right))
        try:
            return CoatingStack(tuple(self.coating_layers), thick, tuple(self.coating_k_p), self.substrate_k_p)
        except ValueError as exc:
            raise ValueError(f"removal.{exc}") from None


@dc.dataclass
class Scenario:
    """A grinding scenario.

    demonstration : ``synthetic_chamfer`` (one pass along the chamfer, the skill learns it directly),
        ``synthetic_surface`` (raster passes over the free-form panel at ``workpiece_position``, encoded as a surface;
        needs ``surface_path``) or the path of a demonstration CSV (relative to the YAML file): one demonstration,
        learnt directly, or, with ``surface_path``, any number of them (a ``demo`` column) encoded as a surface.
    surface_path : start and goal of the grinding path on the encoded surface (see :class:`SurfacePath`); the skill
        then learns that generated path.  surface_model : the encoding's options (:class:`SurfaceEncoding`).
    demo_rate : sampling rate [Hz] of the synthetic demonstration; demo_seed its noise seed.
    n_basis : basis functions per primitive.
    tool : ``pen``, ``disc`` or a model path; workpiece : ``chamfer``, ``panel``, ``none`` or a model path.
    workpiece_position : workpiece frame origin in the robot base frame [m] (as modelled and demonstrated).
    workpiece_error : where the real workpiece is relative to the model: ``[x, y, z]`` [m] (e.g. ``[0, 0, -0.005]``:
        5 mm lower), or Drake's schema Transform ``{translation: [x, y, z], rotation: !Rpy {deg: [r, p, y]}}`` (world
        axes, rotation about the workpiece frame's origin).
    feed_rate [m/s], max_angular_rate [rad/s], max_acceleration [m/s^2] : execution of the shared phase.
    stop_distance [m] : tracking error at which the phase stops (``.inf`` gives a time-driven phase).
    length_scale [m/rad] : pose-path metric of the shared phase.
    force_scale : multiplies the learned normal force.
    settle_time [s] : simulated time after the phase reaches the end; duration [s] : 0 = approach + path + settle.
    control_period [s] : period of the impedance controller and of the phase that drives the primitives (a whole
        multiple of the plant step; the controller samples the primitives only at this period, so a faster phase
        would add cost and nothing else.  The paper ran its impedance controller at 125 Hz and its DMPs at 1 kHz;
        here 8 ms destabilizes the force loop on the stiff contact, 4 ms does not).
    q_nominal : nominal joint posture (7) [rad]; empty = the station's default for the workpiece
        (:func:`geodmp_drake.station.nominal_posture`).
    gains : the controller's ImpedanceGains; approach, push, visualization : see their classes.
    plant_config : Drake's MultibodyPlantConfig.
    simulator_config : Drake's SimulatorConfig (e.g. ``target_realtime_rate``; the plant is discrete, so the
        integrator settings do not apply).
    stop_patience [s], max_accepted_lag [m] : how long the phase waits for a tool that stays behind before it
        accepts the lag as permanent (a misplaced part), and how much it accepts at most
        (:class:`geodmp_drake.timing.PhaseIntegrator`; ``.inf`` patience: wait for ever).
    max_feed_rate [m/s] : the largest ``feed_rate`` the scenario accepts (a cap against typos such as 10 for 0.01).
    relocalize : a measurement of the real workpiece pose during the run (see :class:`Relocalize`).
    goal_change : a new goal sent to the primitives during the run (see :class:`GoalChange`).
    removal : material removal on the workpiece (see :class:`Removal`).
    orientation : the orientation method (:mod:`geodmp_drake.arms`): ``geo`` (the skill: position, orientation and
        force on the shared phase), ``quat`` (the paper's comparison: AL-DMP position and force on the phase,
        Quat-DMP orientation on its own clock scaled to the path's duration) or ``time`` (a time-based DMP
        library's user: all three on one clock, scaled so that the run takes path length / feed rate).
    """

    demonstration: str = "synthetic_chamfer"
    surface_path: SurfacePath = dc.field(default_factory=SurfacePath)
    surface_model: SurfaceEncoding = dc.field(default_factory=SurfaceEncoding)
    demo_rate: float = 100.0
    demo_seed: int = 0
    n_basis: int = 30
    tool: str = "pen"
    workpiece: str = "chamfer"
    workpiece_position: list[float] = dc.field(default_factory=lambda: list(DEFAULT_CHAMFER_POSE))
    workpiece_error: typing.Union[list[float], Transform] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    feed_rate: float = 0.02
    max_angular_rate: float = 1.0
    max_acceleration: float = 0.1
    stop_distance: float = 0.0004
    length_scale: float = 0.1
    force_scale: float = 1.0
    settle_time: float = 0.5
    control_period: float = 0.004
    duration: float = 0.0
    q_nominal: list[float] = dc.field(default_factory=list)
    gains: ImpedanceGains = dc.field(default_factory=ImpedanceGains)
    approach: Approach = dc.field(default_factory=Approach)
    push: Push = dc.field(default_factory=Push)
    visualization: Visualization = dc.field(default_factory=Visualization)
    plant_config: MultibodyPlantConfig = dc.field(default_factory=default_plant_config)
    simulator_config: SimulatorConfig = dc.field(default_factory=SimulatorConfig)
    stop_patience: float = 1.0
    max_accepted_lag: float = 0.002
    max_feed_rate: float = 0.1
    relocalize: Relocalize = dc.field(default_factory=Relocalize)
    goal_change: GoalChange = dc.field(default_factory=GoalChange)
    removal: Removal = dc.field(default_factory=Removal)
    orientation: str = "geo"

    def validate(self) -> "Scenario":
        """Check the values the YAML loader cannot (ranges, vector sizes); raises ValueError naming the field."""
        for name in ("feed_rate", "max_angular_rate", "max_acceleration", "length_scale", "demo_rate"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0.0:
                raise ValueError(f"{name}: expected a finite value > 0, got {v}")
        if not self.stop_distance > 0.0:
            raise ValueError(f"stop_distance: expected a value > 0 m (.inf for a time-driven phase), got {self.stop_distance}")
        dt = self.plant_config.time_step
        ratio = self.control_period / dt if dt > 0 else np.nan
        if not np.isfinite(ratio) or ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"control_period: expected a whole multiple of plant_config.time_step = {dt} s, "
                             f"got {self.control_period}")
        for name in ("force_scale", "settle_time", "duration"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0.0:
                raise ValueError(f"{name}: expected a finite value >= 0, got {v}")
        v = self.workpiece_position
        if len(v) != 3 or not np.all(np.isfinite(v)):
            raise ValueError(f"workpiece_position: expected 3 finite numbers [m], got {v}")
        self.workpiece_error_transform()  # raises on a bad workpiece_error
        if self.feed_rate > self.max_feed_rate:
            raise ValueError(f"feed_rate: expected at most max_feed_rate = {self.max_feed_rate} m/s, got "
                             f"{self.feed_rate} m/s (feeds are in m/s: 20 mm/s is 0.02)")
        self._validate_online()
        if self.q_nominal and len(self.q_nominal) != 7:
            raise ValueError(f"q_nominal: expected 7 joint angles [rad] or an empty list, got {self.q_nominal}")
        if len(self.push.force) != 3 or not np.all(np.isfinite(self.push.force)):
            raise ValueError(f"push.force: expected 3 finite numbers [N], got {self.push.force}")
        for name in ("start", "duration"):
            v = getattr(self.push, name)
            if not np.isfinite(v) or v < 0.0:
                raise ValueError(f"push.{name}: expected a finite time >= 0 s, got {v}")
        dc.replace(self.gains)  # re-runs ImpedanceGains' own checks on the loaded values
        if self.n_basis < 2:
            raise ValueError(f"n_basis: expected an integer >= 2, got {self.n_basis}")
        self._validate_surface()
        self.removal.validate()
        if self.orientation not in ORIENTATIONS:
            raise ValueError(f"orientation: expected one of {', '.join(ORIENTATIONS)}, got {self.orientation!r}")
        return self

    def workpiece_error_transform(self) -> RigidTransform:
        """``workpiece_error`` as a RigidTransform (world axes, about the workpiece frame's origin)."""
        return workpiece_error_transform(self.workpiece_error)

    def real_workpiece_pose(self) -> RigidTransform:
        """Pose of the real workpiece frame in the world: the model's (axes along the world's, at
        ``workpiece_position``) moved by ``workpiece_error``."""
        X = self.workpiece_error_transform()
        return RigidTransform(X.rotation(), np.add(self.workpiece_position, X.translation()))

    def _validate_online(self) -> None:
        if not self.stop_patience > 0.0:
            raise ValueError(f"stop_patience: expected a time > 0 s (.inf: wait for ever), got {self.stop_patience}")
        if not np.isfinite(self.max_accepted_lag) or self.max_accepted_lag < 0.0:
            raise ValueError(f"max_accepted_lag: expected a finite value >= 0 m, got {self.max_accepted_lag}")
        if not np.isfinite(self.max_feed_rate) or self.max_feed_rate <= 0.0:
            raise ValueError(f"max_feed_rate: expected a finite value > 0 m/s, got {self.max_feed_rate}")
        self.relocalize.validate()
        self.goal_change.validate()

    @property
    def surface_panel(self) -> "FreeformPanel | None":
        """The synthetic panel as modelled and demonstrated (at ``workpiece_position``) for ``synthetic_surface``,
        else None."""
        if self.demonstration != "synthetic_surface":
            return None
        return FreeformPanel(origin=tuple(float(v) for v in self.workpiece_position))

    @property
    def true_panel(self) -> "FreeformPanel | None":
        """The real panel of a ``synthetic_surface`` run, at ``workpiece_position + workpiece_error`` (the ground
        truth the run is judged against), else None."""
        if self.demonstration != "synthetic_surface":
            return None
        real = self.real_workpiece_pose()
        if not np.allclose(real.rotation().matrix(), np.eye(3)):
            raise ValueError("workpiece_error: expected no rotation for synthetic_surface (the panel model has a "
                             f"position only), got {real.rotation().ToRollPitchYaw()}")
        return FreeformPanel(origin=tuple(float(v) for v in real.translation()))

    def _validate_surface(self) -> None:
        sp, enc = self.surface_path, self.surface_model
        if not sp.given:
            if self.demonstration == "synthetic_surface":
                raise ValueError("surface_path: expected {start: [x, y], goal: [x, y]} [m] with demonstration: "
                                 "synthetic_surface (the path to grind on the encoded surface), got none")
            return
        if self.demonstration == "synthetic_chamfer":
            raise ValueError("surface_path: expected none with demonstration: synthetic_chamfer (one pass along an "
                             f"edge encodes no surface), got {dc.asdict(sp)}")
        points = {}
        for name in ("start", "goal"):
            v = getattr(sp, name)
            if len(v) != 2 or not np.all(np.isfinite(v)):
                raise ValueError(f"surface_path.{name}: expected 2 finite numbers [x, y] [m], got {v}")
            points[name] = np.asarray(v, dtype=float)
        if np.linalg.norm(points["goal"] - points["start"]) < 1e-3:
            raise ValueError(f"surface_path: expected start and goal at least 1 mm apart, got {sp.start} and {sp.goal}")
        panel = self.surface_panel
        if panel is not None:
            self._validate_raster()
            past = max(0.0, -min(enc.edge_margin))  # how far past the edges the demonstrations run
            for name, (x, y) in points.items():
                if not panel.contains(x, y, margin=-past - 1e-9):  # (round-off of the edge plus past)
                    o = panel.origin
                    where = "on the panel" if past == 0.0 else f"on the panel or at most {past} m past its edges"
                    raise ValueError(f"surface_path.{name}: expected a point {where}, x in "
                                     f"[{o[0] - 0.5 * panel.size_x - past:.4f}, {o[0] + 0.5 * panel.size_x + past:.4f}]"
                                     f" m, y in [{o[1] - 0.5 * panel.size_y - past:.4f}, "
                                     f"{o[1] + 0.5 * panel.size_y + past:.4f}] m, got [{x}, {y}]")
        if sp.orientation not in SURFACE_ORIENTATIONS:
            raise ValueError(f"surface_path.orientation: expected one of {list(SURFACE_ORIENTATIONS)}, got "
                             f"{sp.orientation!r}")
        if enc.grid and (len(enc.grid) != 2 or any(n < 2 for n in enc.grid)):
            raise ValueError(f"surface_model.grid: expected 2 integers >= 2 or [] (chosen from the demonstrations), "
                             f"got {enc.grid}")
        for name in ("width", "radius"):
            v = getattr(enc, name)
            if not np.isfinite(v) or v <= 0.0:
                raise ValueError(f"surface_model.{name}: expected a finite value > 0, got {v}")
        if enc.passes < 2:
            raise ValueError(f"surface_model.passes: expected an integer >= 2, got {enc.passes}")

    def _validate_raster(self) -> None:
        from .removal_sinks import DISC_RADIUS

        enc = self.surface_model
        m = enc.edge_margin
        if len(m) != 2 or not np.all(np.isfinite(m)):
            raise ValueError(f"surface_model.edge_margin: expected 2 finite numbers [x, y] [m], got {m}")
        if not isinstance(enc.keep_pressure, bool):
            raise ValueError(f"surface_model.keep_pressure: expected true or false, got {enc.keep_pressure!r}")
        if enc.keep_pressure and self.tool != "disc":
            raise ValueError(f"surface_model.keep_pressure: expected the 'disc' tool (the disc overhangs the edge), "
                             f"got tool {self.tool!r}")
        least = -DISC_RADIUS if enc.keep_pressure else 0.0
        if min(m) < least:
            raise ValueError(f"surface_model.edge_margin: expected values >= {least} m (past the edges by at most the "
                             f"disc's radius, with keep_pressure: true), got {m}")


def load_scenario(path) -> Scenario:
    """Load and validate a scenario YAML; errors name the file."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"scenario: expected an existing YAML file, got {str(path)!r}")
    try:
        scenario = yaml_load_typed(schema=Scenario, defaults=Scenario(), **_yaml_source(path))
    except Exception as exc:  # Drake raises RuntimeError with a clear message; add the file name
        raise ValueError(f"{path}: {exc}") from None
    try:
        scenario.validate()
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    if scenario.demonstration not in SYNTHETIC_DEMONSTRATIONS and not Path(scenario.demonstration).is_absolute():
        scenario.demonstration = str((path.parent / scenario.demonstration).resolve())
    return scenario

