"""The shipped models (iiwa14, tools, chamfer workpiece, free-form panel), the station builder and TCP inverse
kinematics."""
from __future__ import annotations

import importlib.util

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.geometry import Role  # noqa: E402
from pydrake.multibody.parsing import Parser  # noqa: E402
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402

from geodmp_drake.station import (  # noqa: E402
    CHAMFER_REACHABLE_POSE,
    MODELS_DIR,
    Q_NOMINAL_CHAMFER,
    Q_NOMINAL_PANEL,
    add_grinding_station,
    make_station_plant,
)
from geodmp_drake.tcp_ik import joint_limit_margins, solve_tcp_ik, solve_tcp_path_ik  # noqa: E402
from geodmp_drake.synthetic import DEFAULT_PANEL_POSE, ChamferGeometry, FreeformPanel  # noqa: E402

pytestmark = pytest.mark.drake

Q_TEST = np.array([0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0])


@pytest.fixture(scope="module")
def arm():
    """The bare iiwa14 (base welded) and a context."""
    plant = MultibodyPlant(1e-3)
    model = Parser(plant).AddModels(str(MODELS_DIR / "iiwa14.urdf"))[0]
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", model))
    plant.Finalize()
    return plant, model, plant.CreateDefaultContext()


@pytest.fixture(scope="module")
def pen_station():
    """Stand-alone plant with the pen and the chamfer workpiece at the reachable pose."""
    return make_station_plant("pen", "chamfer", CHAMFER_REACHABLE_POSE)


def _origin(plant, context, frame_name):
    return plant.GetFrameByName(frame_name).CalcPoseInWorld(context).translation()


# ------------------------------------------------------------------------------------------------------- iiwa14

def test_fk_at_zero(arm):
    plant, _, ctx = arm
    plant.SetPositions(ctx, np.zeros(7))
    np.testing.assert_allclose(_origin(plant, ctx, "iiwa_link_7"), [0, 0, 1.261], atol=1e-9)
    np.testing.assert_allclose(_origin(plant, ctx, "iiwa_link_ee"), [0, 0, 1.306], atol=1e-9)
    np.testing.assert_allclose(_origin(plant, ctx, "iiwa_frame_ee"), [0, 0, 1.396], atol=1e-9)


def test_fk_and_gravity_at_test_posture(arm):
    plant, _, ctx = arm
    plant.SetPositions(ctx, Q_TEST)
    np.testing.assert_allclose(_origin(plant, ctx, "iiwa_link_ee"), [0.6916, 0.0, 0.5078], atol=1e-4)
    tau_g = plant.CalcGravityGeneralizedForces(ctx)
    expected = np.array([0.0, 54.843, 0.481, -23.034, 0.695, 0.618, 0.0])
    np.testing.assert_allclose(tau_g, expected, rtol=1e-3, atol=1e-6)


def test_mass_matrix_diagonal_includes_reflected_inertia(arm):
    plant, _, ctx = arm
    plant.SetPositions(ctx, np.zeros(7))
    diag = np.diag(plant.CalcMassMatrix(ctx))
    np.testing.assert_allclose(diag, [3.454, 8.560, 3.414, 4.255, 1.333, 1.179, 1.163], atol=6e-4)


def test_total_arm_mass(arm):
    plant, _, ctx = arm
    assert plant.CalcTotalMass(ctx) == pytest.approx(30.61, abs=1e-9)


def test_joint_limits_actuators_and_damping(arm):
    plant, model, _ = arm
    pos = np.deg2rad([170, 120, 170, 120, 170, 120, 175])
    np.testing.assert_allclose(plant.GetPositionUpperLimits(), pos, atol=1e-9)
    np.testing.assert_allclose(plant.GetPositionLowerLimits(), -pos, atol=1e-9)
    np.testing.assert_allclose(plant.GetVelocityUpperLimits(), np.deg2rad([85, 85, 100, 75, 130, 135, 135]), atol=1e-9)
    np.testing.assert_allclose(plant.GetAccelerationUpperLimits(), [8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72])
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(model)]
    np.testing.assert_allclose([a.effort_limit() for a in actuators], [320, 320, 176, 176, 110, 40, 40])
    np.testing.assert_allclose([a.default_gear_ratio() for a in actuators], [160, 160, 160, 160, 100, 160, 160])
    assert all(a.joint().default_damping() == 0.5 for a in actuators)


def test_collision_geometry_is_primitive_and_wrist_filtered():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 1e-3)
    model = Parser(plant).AddModels(str(MODELS_DIR / "iiwa14.urdf"))[0]
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    ids = {name: plant.GetCollisionGeometriesForBody(plant.GetBodyByName(name, model))
           for name in [f"iiwa_link_{i}" for i in range(8)]}
    shapes = {inspector.GetShape(g).__class__.__name__ for gs in ids.values() for g in gs}
    assert shapes <= {"Sphere", "Cylinder"}
    assert all(ids.values())
    assert inspector.CollisionFiltered(ids["iiwa_link_5"][0], ids["iiwa_link_7"][0])
    assert not inspector.CollisionFiltered(ids["iiwa_link_1"][0], ids["iiwa_link_5"][0])
    assert all(inspector.GetProperties(g, Role.kProximity).HasGroup("hydroelastic") is False
               for gs in ids.values() for g in gs)


def test_models_are_local_files():
    for path in list(MODELS_DIR.glob("*.sdf")) + list(MODELS_DIR.glob("*.urdf")):
        assert "package://" not in path.read_text(), path


# -------------------------------------------------------------------------------------------------------- tools

@pytest.mark.parametrize("tool, length", [("pen", 0.130), ("disc", 0.090)])
def test_tool_tcp_frame_on_the_flange_axis(tool, length):
    station = make_station_plant(tool)
    plant = station.plant
    ctx = plant.CreateDefaultContext()
    for q in (np.zeros(7), Q_TEST):
        plant.SetPositions(ctx, q)
        X_F = plant.GetFrameByName("iiwa_link_ee_kuka").CalcPoseInWorld(ctx)
        X_T = station.tcp_frame.CalcPoseInWorld(ctx)
        X_FT = X_F.inverse() @ X_T
        np.testing.assert_allclose(X_FT.translation(), [0, 0, length], atol=1e-12)
        np.testing.assert_allclose(X_FT.rotation().matrix(), np.eye(3), atol=1e-12)
    plant.SetPositions(ctx, np.zeros(7))
    np.testing.assert_allclose(station.tcp_frame.CalcPoseInWorld(ctx).translation(), [0, 0, 1.306 + length],
                               atol=1e-12)


@pytest.mark.parametrize("tool, modulus", [("pen", 1e7), ("disc", 5e5)])
def test_tool_tip_is_compliant_hydroelastic(tool, modulus):
    builder = DiagramBuilder()
    station = add_grinding_station(builder, tool, "none")
    geometries = station.plant.GetCollisionGeometriesForBody(station.tcp_frame.body())
    assert len(geometries) == 1
    props = station.scene_graph.model_inspector().GetProperties(geometries[0], Role.kProximity)
    assert props.GetProperty("hydroelastic", "hydroelastic_modulus") == modulus
    assert props.GetProperty("material", "coulomb_friction").dynamic_friction() == pytest.approx(0.3)



def test_burr_contact_mesh_is_round_enough_to_cut_with_its_side():
    """The chamfer experiment's burr cuts with its side at the spindle's surface speed: its compliant mesh must be
    a cylinder, not a bar (at the pen's 3 mm hint it was a heptagon, flats at 0.90 r; removal 26 % slow)."""
    builder = DiagramBuilder()
    station = add_grinding_station(builder, "burr", "edge")
    (gid,) = station.plant.GetCollisionGeometriesForBody(station.tcp_frame.body())
    mesh = station.scene_graph.model_inspector().maybe_get_hydroelastic_mesh(gid)
    v = np.array([mesh.vertex(i) for i in range(mesh.num_vertices())])
    r = np.hypot(v[:, 0], v[:, 1])
    assert r.max() == pytest.approx(0.003)
    rim = (r > 0.999 * r.max()) & (np.abs(v[:, 2] - v[:, 2].max()) < 1e-9)
    assert np.cos(np.pi / rim.sum()) >= 0.98, f"{rim.sum()} vertices around the burr"


# ---------------------------------------------------------------------------------------------------- workpiece

def _generator(name: str = "generate_chamfer_workpiece"):
    spec = importlib.util.spec_from_file_location(name, MODELS_DIR / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_workpiece_files_match_the_generator(tmp_path):
    gen = _generator()
    gen.generate(tmp_path)
    for name in (gen.MESH_NAME, gen.SDF_NAME):
        assert (tmp_path / name).read_text() == (MODELS_DIR / name).read_text(), name
    vertices, tris = gen.build_mesh(ChamferGeometry())
    assert len(tris) < 1000
    assert vertices[:, 2].max() == pytest.approx(0.0) and vertices[:, 2].min() == pytest.approx(-0.03)


def test_generator_rejects_bad_segment_count():
    with pytest.raises(ValueError, match="arc_segments"):
        _generator().outline_parameters(ChamferGeometry(), 2)


def test_chamfer_tool_path_lies_on_the_bevel():
    builder = DiagramBuilder()
    station = add_grinding_station(builder, "pen", "chamfer", (0.0, 0.0, 0.0))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    query = station.scene_graph.get_query_output_port().Eval(station.scene_graph.GetMyContextFromRoot(ctx))
    inspector = query.inspector()
    wp_geometry = station.plant.GetCollisionGeometriesForBody(station.plant.GetBodyByName("workpiece"))[0]
    geo = ChamferGeometry()
    pos, _ = geo.tool_pose(np.linspace(0.0, geo.length, 300))

    def distance(p):
        hits = [d for d in query.ComputeSignedDistanceToPoint(p, 0.05) if d.id_G == wp_geometry]
        assert hits, p
        return hits[0].distance

    assert inspector.GetShape(wp_geometry).__class__.__name__ == "Mesh"
    d = np.array([distance(p) for p in pos])
    assert np.abs(d).max() < 2e-5  # the chord sag of the 64-piece half circle is 12 um
    assert distance([-0.05, 0.0, 0.001]) == pytest.approx(0.001, abs=1e-9)  # above the top face
    assert distance([-0.05, 0.0, -0.015]) < -0.01  # inside the plate


# -------------------------------------------------------------------------------------------- free-form panel

def _read_obj(path):
    vertices, faces = [], []
    for line in path.read_text().splitlines():
        if line.startswith("v "):
            vertices.append([float(v) for v in line.split()[1:]])
        elif line.startswith("f "):
            faces.append([int(v) - 1 for v in line.split()[1:]])
    return np.array(vertices), np.array(faces)


@pytest.fixture(scope="module")
def panel_generator():
    return _generator("generate_freeform_panel")


def test_panel_files_match_the_generator(tmp_path, panel_generator):
    gen = panel_generator
    gen.generate(tmp_path)
    for name in (gen.MESH_NAME, gen.SDF_NAME):
        assert (tmp_path / name).read_text() == (MODELS_DIR / name).read_text(), name


def test_panel_mesh_is_the_surface_within_its_facet_tolerance(panel_generator):
    """The committed mesh, read back: closed and outward, every top vertex on h(x, y) (to the file's 1 nm digits),
    and the facets within the stated 0.1 mm of h everywhere (checked on a finer lattice than the generator's)."""
    gen = panel_generator
    vertices, faces = _read_obj(MODELS_DIR / gen.MESH_NAME)
    _generator().check_outward(vertices, faces, "committed panel")
    panel = gen.panel_frame()
    assert gen.FACET_TOLERANCE == 1e-4
    err = gen.top_surface_error(vertices, faces, samples=40)
    assert err <= gen.FACET_TOLERANCE  # measured 0.095 mm
    top = vertices[:, 2] > -gen.THICKNESS + 1e-9
    np.testing.assert_allclose(vertices[top, 2], panel.height(vertices[top, 0], vertices[top, 1]), atol=2e-9)
    np.testing.assert_allclose(vertices[~top, 2], -gen.THICKNESS, atol=1e-12)
    np.testing.assert_allclose(vertices[:, :2].min(axis=0), [-0.5 * panel.size_x, -0.5 * panel.size_y], atol=1e-12)
    np.testing.assert_allclose(vertices[:, :2].max(axis=0), [0.5 * panel.size_x, 0.5 * panel.size_y], atol=1e-12)
    assert len(faces) < 1500  # 1036: the contact cost grows with the triangles under the disc (see the generator)
    # The refinement follows the tolerance: at 1 mm the 12.5 mm base grid (384 triangles) is already enough.
    assert len(gen.refine_top(panel, 1e-3)[1]) == 2 * 16 * 12


def test_panel_generator_rejects_bad_parameters(panel_generator):
    with pytest.raises(ValueError, match="tolerance"):
        panel_generator.refine_top(panel_generator.panel_frame(), 0.0)
    with pytest.raises(ValueError, match="thickness"):
        panel_generator.build_mesh(None, 1e-3, 0.01)  # above the dip (-12 mm)


def test_panel_in_the_station_is_rigid_hydroelastic_at_the_panel_pose():
    builder = DiagramBuilder()
    station = add_grinding_station(builder, "disc", "panel", DEFAULT_PANEL_POSE)
    plant = station.plant
    X = plant.GetFrameByName("panel").CalcPoseInWorld(plant.CreateDefaultContext())
    np.testing.assert_allclose(X.translation(), DEFAULT_PANEL_POSE)
    np.testing.assert_allclose(X.rotation().matrix(), np.eye(3))
    geometries = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("panel"))
    assert len(geometries) == 1
    inspector = station.scene_graph.model_inspector()
    assert inspector.GetShape(geometries[0]).__class__.__name__ == "Mesh"
    props = inspector.GetProperties(geometries[0], Role.kProximity)
    assert props.HasGroup("hydroelastic")
    assert props.GetProperty("material", "coulomb_friction").dynamic_friction() == pytest.approx(0.3)


def test_the_disc_touches_the_panel_where_the_surface_is():
    """The disc in the design orientation over the crest of the bump (convex: it touches at its centre): no contact
    0.2 mm above the true surface, a few newtons 0.5 mm into it."""
    from geodmp_drake import quaternion as quat

    builder = DiagramBuilder()
    station = add_grinding_station(builder, "disc", "panel", DEFAULT_PANEL_POSE)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    plant = station.plant
    pctx = plant.GetMyMutableContextFromRoot(ctx)
    ik = make_station_plant("disc")
    panel = FreeformPanel()
    x, y = panel.origin[0] - 0.045, panel.origin[1] + 0.015  # the bump's crest
    q_wxyz = panel.orientation(x, y)
    forces = []
    for depth in (-2e-4, 5e-4):
        target = panel.point(x, y) + depth * quat.tool_axis(q_wxyz)
        q = solve_tcp_ik(ik.plant, ik.tcp_frame, target, q_wxyz, Q_NOMINAL_PANEL)
        q = solve_tcp_ik(ik.plant, ik.tcp_frame, target, q_wxyz, q, position_tolerance=3e-6)
        plant.SetPositions(pctx, station.iiwa, q)
        results = plant.get_contact_results_output_port().Eval(pctx)
        forces.append(sum(np.linalg.norm(results.hydroelastic_contact_info(i).F_Ac_W().translational())
                          for i in range(results.num_hydroelastic_contacts())))
    assert forces[0] == 0.0
    assert 1.0 < forces[1] < 20.0  # measured 5.6 N (E 5e5 Pa, radius of curvature 0.13 m)


# ------------------------------------------------------------------------------------------------------ station

def test_station_in_a_diagram_uses_the_lagged_hydroelastic_plant():
    builder = DiagramBuilder()
    station = add_grinding_station(builder, "disc", "chamfer", CHAMFER_REACHABLE_POSE)
    assert station.plant.time_step() == 1e-3
    assert station.plant.get_discrete_contact_approximation().name == "kLagged"
    assert station.plant.get_contact_model().name == "kHydroelasticWithFallback"
    assert station.plant.num_positions() == 7
    X = station.plant.GetFrameByName("workpiece").CalcPoseInWorld(station.plant.CreateDefaultContext())
    np.testing.assert_allclose(X.translation(), CHAMFER_REACHABLE_POSE)


@pytest.mark.parametrize("kwargs, field", [
    (dict(tool="hammer"), "tool"),
    (dict(workpiece="missing.sdf"), "workpiece"),
    (dict(workpiece_pose=(0.0, 0.0)), "workpiece_pose"),
    (dict(workpiece_pose=(0.5, 0, 0, 2.0, 0, 0, 0)), "workpiece_pose"),
])
def test_station_rejects_bad_choices(kwargs, field):
    with pytest.raises(ValueError, match=field):
        add_grinding_station(MultibodyPlant(1e-3), **kwargs)


def test_station_rejects_a_finalized_plant():
    plant = MultibodyPlant(1e-3)
    plant.Finalize()
    with pytest.raises(ValueError, match="builder_or_plant"):
        add_grinding_station(plant)


# ----------------------------------------------------------------------------------------------------------- IK

def _chamfer_path(samples=60):
    geo = ChamferGeometry()
    pos, quat = geo.tool_pose(np.linspace(0.0, geo.length, samples))
    return pos + np.asarray(CHAMFER_REACHABLE_POSE), quat


def test_ik_reaches_the_whole_chamfer_path_inside_the_limits(pen_station):
    plant, tcp = pen_station.plant, pen_station.tcp_frame
    pos, quat = _chamfer_path()
    q_path = solve_tcp_path_ik(plant, tcp, pos, quat, Q_NOMINAL_CHAMFER)
    margins = joint_limit_margins(plant, q_path)
    assert margins.min() > 0.3, margins
    assert margins[6] > 0.8, margins  # joint 7 while the tool axis turns 180 deg about vertical
    ctx = plant.CreateDefaultContext()
    for k in (0, len(pos) // 2, len(pos) - 1):
        plant.SetPositions(ctx, q_path[k])
        X = tcp.CalcPoseInWorld(ctx)
        assert np.abs(X.translation() - pos[k]).max() <= 1.01e-4
    np.testing.assert_allclose(q_path[0], Q_NOMINAL_CHAMFER, atol=1e-3)


def test_ik_refuses_an_unreachable_pose(pen_station):
    with pytest.raises(ValueError, match="reachable"):
        solve_tcp_ik(pen_station.plant, pen_station.tcp_frame, [1.5, 0.0, 0.3], [0.0, 1.0, 0.0, 0.0],
                     Q_NOMINAL_CHAMFER)


def test_path_ik_names_the_unreachable_pose(pen_station):
    pos, quat = _chamfer_path(5)
    pos[3] = [1.5, 0.0, 0.3]
    with pytest.raises(ValueError, match=r"positions\[3\]"):
        solve_tcp_path_ik(pen_station.plant, pen_station.tcp_frame, pos, quat, Q_NOMINAL_CHAMFER, max_joint_step=1.0)


@pytest.mark.parametrize("kwargs, field", [
    (dict(position=[0.5, 0.0]), "position"),
    (dict(quaternion_wxyz=[2.0, 0.0, 0.0, 0.0]), "quaternion_wxyz"),
    (dict(q_seed=np.zeros(6)), "q_seed"),
    (dict(joint_margin=-0.1), "joint_margin"),
    (dict(position_tolerance=0.0), "position_tolerance"),
])
def test_ik_validates_its_inputs(pen_station, kwargs, field):
    args = dict(position=[0.5, 0.0, 0.2], quaternion_wxyz=[0.0, 1.0, 0.0, 0.0], q_seed=Q_NOMINAL_CHAMFER)
    options = {k: kwargs.pop(k) for k in list(kwargs) if k not in args}
    args.update(kwargs)
    with pytest.raises(ValueError, match=field):
        solve_tcp_ik(pen_station.plant, pen_station.tcp_frame, **args, **options)


def test_tool_and_workpiece_can_be_given_as_paths():
    station = make_station_plant(str(MODELS_DIR / "grinding_disc.sdf"), MODELS_DIR / "chamfer_workpiece.sdf",
                                 CHAMFER_REACHABLE_POSE)
    ctx = station.plant.CreateDefaultContext()
    np.testing.assert_allclose(station.tcp_frame.CalcPoseInWorld(ctx).translation(), [0, 0, 1.396], atol=1e-12)
    assert station.workpiece is not None


def test_ik_restarts_where_the_solver_stalls_from_its_seed():
    """A reachable pose 20 mm past the panel's corner on which the solver stalls when started from this seed (a
    posture a few cm away): the restart from the seed moved by RESTART_STEP finds it, close to the seed."""
    from geodmp_drake.tcp_ik import RESTART_STEP

    disc = make_station_plant("disc")
    q_seed = [0.24984333122234628, 1.5286638903117016, -0.7194105495807728, -1.083696643435601, -2.087691604084459,
              -0.8054150743118345, -0.6119070084448819]
    p = [0.670000015200048, -0.07929166666666666, -0.10567415849634695]
    q_wxyz = [0.013716032732052847, 0.9994062117870264, -0.007515802485852475, 0.03070190548797122]
    q = solve_tcp_ik(disc.plant, disc.tcp_frame, p, q_wxyz, q_seed)
    assert np.abs(q - q_seed).max() < 5 * RESTART_STEP
