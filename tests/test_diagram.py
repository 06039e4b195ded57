"""The grinding diagram end to end: wiring, a short chamfer segment, determinism, faults, bad input and the CLI.

Every run is short (the approach ends at ``gd.grinding_start`` ~1.7 s; a full chamfer is ~22 s simulated) and the
skill is fitted once per module.  The bounds below were set from measured runs (pydrake 1.51.1, default scenario)
with margin; the measured values are given next to each bound.
"""
from __future__ import annotations

import dataclasses as dc
import json
import re
import time

import numpy as np
import pytest

pytest.importorskip("pydrake")

from geodmp_drake import quaternion as quat  # noqa: E402
from geodmp_drake import simulation as simulation_module  # noqa: E402
from geodmp_drake.diagram import build_grinding_diagram  # noqa: E402
from geodmp_drake.metrics import PathReference, orientation_error_at_position  # noqa: E402
from geodmp_drake.grinding_metrics import grinding_metrics  # noqa: E402
from geodmp_drake.runner import skill_from_scenario  # noqa: E402
from geodmp_drake.scenario import Push, Scenario, load_scenario  # noqa: E402
from geodmp_drake.skill import GrindingSkill  # noqa: E402
from geodmp_drake.simulation import simulate  # noqa: E402
from geodmp_drake.systems.geodesic_phase import GeodesicPhase  # noqa: E402

# The iiwa14's joint torque limits [N m] (reference/iiwa14.md); the controller takes them from the model file.
IIWA_EFFORT_LIMITS = np.array([320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0])

pytestmark = pytest.mark.drake

ONLINE_INPUTS = {"goal", "task_frame"}  # the primitives' optional inputs
SEGMENT = 1.5  # [s] of grinding simulated after the approach in the nominal runs
BAND = 0.10  # "the force has recovered": within +-10 % of the desired force, and it stays there


# ------------------------------------------------------------------------------------------------ fixtures -------

@pytest.fixture(scope="module")
def scenario():
    return Scenario()


@pytest.fixture(scope="module")
def skill(scenario):
    return skill_from_scenario(scenario)


@pytest.fixture(scope="module")
def nominal(scenario, skill):
    gd = build_grinding_diagram(scenario, skill)
    return gd, simulate(gd, duration=gd.grinding_start + SEGMENT)


def _run(scenario, skill, duration_after_start, *, time_driven=False, **changes):
    gd = build_grinding_diagram(dc.replace(scenario, **changes), skill, time_driven=time_driven)
    return gd, simulate(gd, duration=gd.grinding_start + duration_after_start)


def _assert_stable(result):
    """No NaN anywhere (simulate() also refuses them) and the torques inside the iiwa's effort limits."""
    for name, arr in result.logs.items():
        assert np.all(np.isfinite(arr)), name
    assert np.all(np.abs(result.logs["torque"]) <= IIWA_EFFORT_LIMITS + 1e-9)


def _fast_desired_force(logs):
    """The desired force (logged every 4 ms) at the 1 ms contact samples."""
    return np.interp(logs["t_contact"], logs["t"], logs["desired_force"][:, 0])


def _recovery_time(logs, after: float) -> float:
    """Time [s] from ``after`` until the measured normal force (1 ms samples) enters the +-BAND band around the
    desired force for good; inf if it is outside the band at the end of the run."""
    tc = logs["t_contact"]
    f, f_des = logs["contact"][:, 0], _fast_desired_force(logs)
    outside = np.flatnonzero((np.abs(f - f_des) > BAND * f_des) & (tc >= after))
    if not len(outside):
        return 0.0
    if outside[-1] == len(tc) - 1:
        return np.inf
    return float(tc[outside[-1] + 1] - after)


def _path_tangent(skill, scenario, t_after_start: float) -> np.ndarray:
    """Unit path tangent where the undisturbed tool is ``t_after_start`` s after grinding starts."""
    ro = skill.rollout()
    times = skill.phase_times(ro, scenario.feed_rate, scenario.max_angular_rate, scenario.max_acceleration)
    s = ro.at(float(np.interp(t_after_start, times, ro.sigma)))
    return s["dposition"] / np.linalg.norm(s["dposition"])


def _nominal_phase_advance(skill, scenario, t0: float, t1: float) -> float:
    """How far sigma advances between t0 and t1 s after grinding starts in the offline (undisturbed) timing."""
    ro = skill.rollout()
    times = skill.phase_times(ro, scenario.feed_rate, scenario.max_angular_rate, scenario.max_acceleration)
    return float(np.interp(t1, times, ro.sigma) - np.interp(t0, times, ro.sigma))


# --------------------------------------------------------------------------------------- 1. structure -------

def _incoming(diagram):
    """{(receiving system name, input port name): (sending system, output port name)} of a built diagram."""
    out = {}
    for (dst, ip), (src, op) in diagram.connection_map().items():
        out[dst.get_name(), dst.get_input_port(ip).get_name()] = (src, src.get_output_port(op).get_name())
    return out


def test_the_named_systems_exist_and_are_in_the_diagram(nominal):
    gd, _ = nominal
    names = {"phase", "al_dmp", "geo_dmp", "force_rbf", "posture", "approach", "impedance_controller",
             "tool_force_sensor", "tcp_pose"}
    assert names <= set(gd.systems)
    in_diagram = {s.get_name(): s for s in gd.diagram.GetSystems()}
    for name in names | {"plant", "scene_graph"}:
        assert name in in_diagram, name
    for name in names:  # the dict holds the very systems that were wired, not copies
        assert in_diagram[name] is gd.systems[name], name
    assert in_diagram["plant"] is gd.plant
    assert set(gd.loggers) == {"phase", "tracking_error", "accepted_lag", "desired_pose", "desired_force",
                               "measured_pose", "measured_force", "torque", "contact"}


def test_every_primitive_reads_the_one_shared_phase(nominal):
    gd, _ = nominal
    phases = [s for s in gd.diagram.GetSystems() if isinstance(s, GeodesicPhase)]
    assert len(phases) == 1 and phases[0] is gd.systems["phase"]
    incoming = _incoming(gd.diagram)
    for name in ("al_dmp", "geo_dmp", "force_rbf", "posture"):
        src, port = incoming[name, "phase"]
        assert src is phases[0] and port == "phase", name
        # Besides the phase, only the optional goal / task_frame inputs (unconnected: no goal change, no probe).
        others = {gd.systems[name].get_input_port(i).get_name() for i in range(gd.systems[name].num_input_ports())}
        assert others - {"phase"} <= ONLINE_INPUTS, f"{name} reads something besides the phase"
        assert not any((name, port) in incoming for port in ONLINE_INPUTS), name
    # Nothing else drives a 'phase' input (the loggers aside), and the phase is closed through the measured TCP pose.
    logs = {"log_control_mux"}
    assert {k for k, (src, _) in incoming.items() if src is phases[0] and k[1] != "data" and k[0] not in logs} == \
        {(n, "phase") for n in ("al_dmp", "geo_dmp", "force_rbf", "posture")}
    src, port = incoming["phase", "tcp_pose"]
    assert src is gd.systems["tcp_pose"] and port == "tcp_pose"
    # The graphviz view agrees: every primitive's port 0 (its only input, 'phase') is fed by the phase's output 0.
    dot = gd.diagram.GetGraphvizString(max_depth=1)
    node = {name: sid for sid, name in re.findall(r"(s\d+) \[shape=none.*?name=(\w+)", dot, re.S)}
    edges = re.findall(r"(s\d+):y(\d+)(?::e)? -> (s\d+):u(\d+)", dot)
    fed = {(dst, u) for src, y, dst, u in edges if src == node["phase"] and y == "0"}
    for name in ("al_dmp", "geo_dmp", "force_rbf", "posture"):
        assert (node[name], "0") in fed, name
        assert [e for e in edges if e[2] == node[name]] == [(node["phase"], "0", node[name], "0")], name


def test_controller_ports_and_wiring(nominal):
    gd, _ = nominal
    c = gd.systems["impedance_controller"]
    sizes = {c.get_input_port(i).get_name(): c.get_input_port(i).size() for i in range(c.num_input_ports())}
    assert sizes == {"iiwa_state": 14, "desired_pose": 7, "desired_velocity": 6, "desired_acceleration": 6,
                     "desired_force": 1, "measured_force": 1, "nominal_posture": 7, "path_tangent": 3}
    assert c.num_output_ports() == 1 and c.GetOutputPort("iiwa_torque").size() == 7
    incoming = _incoming(gd.diagram)
    for name in ("desired_pose", "desired_velocity", "desired_acceleration", "desired_force"):
        src, port = incoming["impedance_controller", name]
        assert src is gd.systems["approach"] and port == name
    assert incoming["impedance_controller", "measured_force"] == (gd.systems["tool_force_sensor"], "normal_force")
    assert incoming["impedance_controller", "nominal_posture"] == (gd.systems["posture"], "nominal_posture")
    assert incoming["impedance_controller", "iiwa_state"][0] is gd.plant
    assert incoming["approach", "reference_force"] == (gd.systems["force_rbf"], "force")
    # Every input of every system is connected (no silently unconnected port).
    for s in gd.diagram.GetSystems():
        for i in range(s.num_input_ports()):
            port = s.get_input_port(i)
            if s is gd.plant:
                continue  # the plant has optional inputs (other instances' actuation, applied forces, ...)
            if port.get_name() in ONLINE_INPUTS and s.get_name() in ("al_dmp", "geo_dmp", "force_rbf"):
                continue  # optional: a goal change or a workpiece probe (tests/test_online_dmp.py)
            assert (s.get_name(), port.get_name()) in incoming, f"{s.get_name()}.{port.get_name()} unconnected"


# -------------------------------------------------------------------------------- 2. a chamfer segment -------

def test_logs_have_the_documented_shapes_and_rates(nominal, scenario):
    gd, result = nominal
    L = result.logs
    t, tc = L["t"], L["t_contact"]
    assert result.simulated == pytest.approx(gd.grinding_start + SEGMENT)
    np.testing.assert_allclose(np.diff(t), scenario.control_period, atol=1e-9)
    np.testing.assert_allclose(np.diff(tc), scenario.plant_config.time_step, atol=1e-9)
    for name, width in (("phase", 3), ("tracking_error", 1), ("desired_pose", 7), ("desired_force", 1),
                        ("measured_pose", 7), ("measured_force", 1), ("torque", 7)):
        assert L[name].shape == (len(t), width), name
    assert L["contact"].shape == (len(tc), 5)
    assert set(np.unique(L["contact"][:, 4])) <= {0.0, 1.0}
    # The 4 ms normal force is the 1 ms one, sampled (the sensor sums the contact results; the 1 ms log is
    # recovered from the arm's generalized contact forces after the run: geodmp_drake.contact_log).
    np.testing.assert_allclose(L["measured_force"][:, 0], np.interp(t, tc, L["contact"][:, 0]), atol=1e-9)


def test_a_chamfer_segment_holds_contact_force_and_pose(nominal):
    gd, result = nominal
    _assert_stable(result)
    L = result.logs
    m = grinding_metrics(result, gd)
    tc = L["t_contact"]
    after = tc >= gd.grinding_start
    # Contact on every 1 ms step after grinding starts (measured: 100 %).
    assert np.mean(L["contact"][after, 4] > 0.5) >= 0.99
    assert m["contact_fraction"] >= 0.99
    # Normal force RMS error <= 5 % of the demonstrated force (measured 0.31 %), computed here from the 1 ms samples
    # too, not only by the report.
    err = L["contact"][after, 0] - _fast_desired_force(L)[after]
    mean_demo = float(np.mean(gd.skill.samples.force))
    assert np.sqrt(np.mean(err ** 2)) <= 0.05 * mean_demo
    assert m["force_rms_error_pct"] <= 5.0
    # First contact happens during the approach, its peak <= 1.5 x the set point (measured 1.20).
    assert m["first_contact_s"] < gd.grinding_start
    assert m["first_contact_peak_ratio"] <= 1.5
    # The set point the approach ramps to is the learned force at the start of the path.
    assert m["force_setpoint_start_N"] == pytest.approx(float(gd.rollout.force[0]), rel=0.02)
    # Pose tracking during contact (measured: 0.035 deg, 0.17 mm).
    assert m["orientation_tracking_max_deg"] <= 1.0
    assert m["tangential_error_max_mm"] <= 1.0


def test_the_phase_waits_for_the_approach_then_advances_at_the_feed(nominal, skill, scenario):
    gd, result = nominal
    L = result.logs
    t, sigma, rate = L["t"], L["phase"][:, 0], L["phase"][:, 1]
    assert np.all(sigma[t < gd.grinding_start - 1e-9] == 0.0)
    assert np.all(np.diff(sigma) >= 0.0) and np.all(rate >= 0.0)
    expected = _nominal_phase_advance(skill, scenario, 0.0, SEGMENT)
    # Undisturbed, the online phase keeps to the offline timing (measured: sigma 0.0526 vs 0.0534 offline).
    assert sigma[-1] == pytest.approx(expected, rel=0.1)
    assert L["tracking_error"][t >= gd.grinding_start, 0].max() < scenario.stop_distance
    # The commanded position is the AL-DMP at the logged phase (after the approach: no back-off any more).
    g = t >= gd.grinding_start + 0.01
    ref = gd.rollout.sample(sigma[g])
    np.testing.assert_allclose(L["desired_pose"][g, :3], ref["position"], atol=1e-6)
    # rtol 2e-5: the phase map is applied node by node offline, at the phase online (interpolation order)
    np.testing.assert_allclose(L["desired_force"][g, 0], scenario.force_scale * ref["force"], rtol=2e-5)
    # The commanded orientation is the Geo-DMP's at the logged phase, through the same map (measured 6.5e-4 deg;
    # the online systems' bound against the default rollout is 0.05 deg)
    assert np.degrees(quat.distance(L["desired_pose"][g, 3:], ref["quaternion"]).max()) < 0.005


# ------------------------------------------------------------------------------------- 3. determinism -------

def test_the_same_scenario_gives_the_same_logs(nominal, scenario, skill):
    gd, first = nominal
    _, rebuilt = _run(scenario, skill, SEGMENT)  # a second build from the same inputs
    again = simulate(gd, duration=gd.grinding_start + SEGMENT)  # the same diagram simulated a second time
    for other in (rebuilt, again):
        assert set(other.logs) == set(first.logs)
        for name, arr in first.logs.items():
            np.testing.assert_array_equal(other.logs[name], arr, err_msg=name)


# ------------------------------------------------------------------------------------------- 4. faults -------

@pytest.fixture(scope="module")
def lowered(scenario, skill):
    """The real workpiece 5 mm lower than modelled (and demonstrated): contact is lost at the end of the approach.

    (The lowered bevel is 5 mm x cos 45 deg = 3.5 mm further along the tool axis, but on its axis line the burr
    passes the bevel's 4 mm wide face and lands on its top edge / the top face: the contact force turns vertical
    and the tool slides ~9 mm inwards.)"""
    return _run(scenario, skill, 2.0, workpiece_error=[0.0, 0.0, -0.005])


def test_workpiece_5mm_lower_stays_stable_and_the_force_recovers(lowered):
    gd, result = lowered
    _assert_stable(result)
    L = result.logs
    tc, contact = L["t_contact"], L["contact"][:, 4] > 0.5
    first = tc[np.flatnonzero(contact)[0]]
    # The loss of contact is real: no contact at all during the approach (nominal: first contact at 1.05 s).
    assert first > gd.grinding_start
    # The tool, force controlled along its axis, travels to the part: first contact 0.081 s after grinding
    # starts, within 10 % of the desired force for good 0.42 s after it (bound 0.75 s), peak 1.33 x.
    assert first - gd.grinding_start < 0.3
    assert _recovery_time(L, gd.grinding_start) <= 0.75
    assert L["contact"][tc >= first, 0].max() <= 1.5 * _fast_desired_force(L)[-1]
    assert np.all(contact[tc >= first + 0.05])
    # Observed: the phase does NOT wait for contact; it starts at grinding_start like in the nominal run (it
    # reacts to tangential and orientation error only, not to force).
    sigma = np.interp(first, L["t"], L["phase"][:, 0])
    assert sigma > 0.0
    # Phase stopping keeps the command within the stop distance of the tool, plus the lag the phase accepts once
    # it has waited for stop_patience (measured max 0.467 mm with 0.11 mm accepted).
    assert L["tracking_error"][:, 0].max() <= 1.1 * gd.scenario.stop_distance + L["accepted_lag"][:, 0].max()


@pytest.mark.xfail(strict=True, reason="known: with the part 5 mm low the burr misses the 4 mm bevel and rides "
                   "the edge of the top face; it stick-slips there and the phase, waiting for it, advances at "
                   "about half the nominal rate (0.039 against 0.072 in 2 s)")
def test_workpiece_5mm_lower_the_path_keeps_progressing(lowered, skill, scenario):
    gd, result = lowered
    sigma = result.logs["phase"][:, 0]
    assert sigma[-1] >= 0.7 * _nominal_phase_advance(skill, scenario, 0.0, 2.0)


def test_part_moved_away_along_the_tool_axis_force_recovers_and_the_path_goes_on(scenario, skill):
    """The bevel 3.5 mm further along the tool axis (the burr meets the bevel mid-line again): a clean loss of
    contact of 3.5 mm of travel."""
    axis = np.array([0.0, 1.0, -1.0]) / np.sqrt(2.0)  # the tool axis on the first leg
    gd, result = _run(scenario, skill, 1.5, workpiece_error=(0.0035 * axis).tolist())
    _assert_stable(result)
    L = result.logs
    tc, contact = L["t_contact"], L["contact"][:, 4] > 0.5
    first = tc[np.flatnonzero(contact)[0]]
    assert first > gd.grinding_start
    # Measured: first contact 0.055 s, within the band 0.25 s after grinding starts (bound 0.6 s).  (The re-contact
    # peak is 1.54 x the set point: the free tool arrives at f_des / D ~ 12 mm/s; not bounded here.)
    assert _recovery_time(L, gd.grinding_start) <= 0.6
    # Here the path goes on at the nominal pace (measured sigma 0.0529 vs 0.0534 offline).
    sigma = L["phase"][:, 0]
    assert sigma[-1] >= 0.8 * _nominal_phase_advance(skill, scenario, 0.0, 1.5)
    m = grinding_metrics(result, gd)
    assert m["orientation_tracking_max_deg"] <= 1.0


PUSH_AT = 0.8  # [s] after grinding starts (on the first leg, tangent +x)


@pytest.mark.parametrize("side", [-1.0, 1.0], ids=["outward", "inward"])
def test_a_sudden_sideways_push_is_rejected(nominal, scenario, skill, side):
    """30 N horizontal, across the path, for 0.1 s.  Outward (-y) partly lifts the burr off the bevel (contact lost
    for ~66 ms); inward (+y) presses it in (30 N peak)."""
    duration = 0.1
    start = nominal[0].grinding_start + PUSH_AT
    gd, result = _run(scenario, skill, PUSH_AT + duration + 1.0,
                      push=Push(start=start, duration=duration, force=[0.0, 30.0 * side, 0.0]))
    _assert_stable(result)
    L = result.logs
    tc = L["t_contact"]
    f, f_des = L["contact"][:, 0], _fast_desired_force(L)
    during = (tc >= start) & (tc < start + duration + 0.05)
    # The push really disturbs the force (by more than 50 % of the set point) ...
    assert np.abs(f[during] - f_des[during]).max() > 0.5 * f_des[during].mean()
    # ... and it recovers within 0.5 s after the push (measured: 0.24 s outward, 0.30 s inward).
    assert _recovery_time(L, start + duration) <= 0.5
    # In contact again for good after 0.2 s, and the path goes on (not stuck in phase stopping).
    assert np.all(L["contact"][tc >= start + duration + 0.2, 4] > 0.5)
    # The report counts the 1 ms steps without contact (outward: 68 of them) in its window [start, last 4 ms log].
    grind = (tc >= gd.grinding_start) & (tc <= L["t"][-1])
    lost = int(np.sum(L["contact"][grind, 4] < 0.5))
    assert (lost > 20) == (side < 0)
    assert grinding_metrics(result, gd)["contact_fraction"] == pytest.approx(1.0 - lost / grind.sum(), abs=1e-9)
    t, sigma = L["t"], L["phase"][:, 0]
    resumed = sigma[-1] - np.interp(start + duration + 0.3, t, sigma)
    assert resumed >= 0.5 * _nominal_phase_advance(skill, scenario, PUSH_AT + 0.4, PUSH_AT + 1.1)


HOLD_AT, HOLD_FOR, HOLD_FORCE = 5.5, 0.5, 5.0  # [s after grinding starts], [s], [N]


@pytest.fixture(scope="module")
def held_back(nominal, scenario, skill):
    """A 5 N push against the path tangent for 0.5 s on the half circle, 5.5 s after grinding starts (the
    orientation turns ~1 deg per mm of path there), with phase stopping and time-driven.  With the controller's
    friction compensation towards a lagging command, 5 N holds the tool back without dragging it backwards."""
    start = nominal[0].grinding_start + HOLD_AT
    force = (-HOLD_FORCE * _path_tangent(skill, scenario, HOLD_AT + 0.5 * HOLD_FOR)).tolist()
    push = Push(start=start, duration=HOLD_FOR, force=force)
    runs = {}
    for time_driven in (False, True):
        runs[time_driven] = _run(scenario, skill, HOLD_AT + HOLD_FOR + 0.5, time_driven=time_driven, push=push)
    return start, runs


def test_held_back_on_the_half_circle_orientation_waits_for_position(held_back, skill, scenario):
    start, runs = held_back
    gd, result = runs[False]
    _assert_stable(result)
    L = result.logs
    t, sigma, err = L["t"], L["phase"][:, 0], L["tracking_error"][:, 0]
    before = (t > gd.grinding_start + 0.5) & (t < start)
    during = (t >= start) & (t < start + HOLD_FOR)
    # The push really holds the tool back: the tracking error rises from ~0.1 mm to the stop distance (0.40 mm).
    assert err[before].max() < 0.5 * scenario.stop_distance
    assert err[during].max() >= 0.9 * scenario.stop_distance
    # The phase stops (measured: sigma advances 0.0070 in the window vs 0.0364 undisturbed) ...
    advance = sigma[during][-1] - sigma[during][0]
    assert advance < 0.4 * _nominal_phase_advance(skill, scenario, HOLD_AT, HOLD_AT + HOLD_FOR)
    assert L["phase"][during, 1].min() == 0.0
    # ... so the commanded orientation stays in step with the tool's actual position (measured 0.40 deg; by design
    # about stop_distance x the orientation rate, 0.4 mm x ~1.1 deg/mm) ...
    m = grinding_metrics(result, gd)
    assert m["synchronization_max_deg"] <= 0.5
    # (the report's number is the commanded orientation vs the skill's own at the tool's actual position)
    grind = t >= gd.grinding_start
    own, _ = orientation_error_at_position(PathReference(gd.rollout.position, gd.rollout.quaternion),
                                           L["measured_pose"][grind, :3], L["desired_pose"][grind, 3:])
    assert np.rad2deg(own.max()) == pytest.approx(m["synchronization_max_deg"], rel=1e-9)
    # ... and the command never leads the held tool by much more than the stop distance.
    assert err.max() <= 1.25 * scenario.stop_distance
    # Orientation keeps tracking the (waiting) command on the turn (measured max 0.08 deg).
    assert m["orientation_tracking_max_deg"] <= 1.0
    # The force is kept meanwhile (measured max error 0.59 N).
    assert m["contact_fraction"] >= 0.99
    assert m["force_max_abs_error_N"] <= 0.1 * m["demonstrated_mean_force_N"]


def test_held_back_time_driven_loses_synchronization(held_back, scenario):
    _, runs = held_back
    stopped = grinding_metrics(runs[False][1], runs[False][0])["synchronization_max_deg"]
    gd, result = runs[True]
    _assert_stable(result)
    L = result.logs
    t = L["t"]
    # The clock keeps going: no phase stopping (the rate never drops to 0 in the window) ...
    during = (t >= gd.scenario.push.start) & (t < gd.scenario.push.start + HOLD_FOR)
    assert L["phase"][during, 1].min() > 0.0
    # ... so the command runs ahead of the held tool and orientation loses step with position
    # (measured 2.1 deg vs 0.40 deg with phase stopping; tracking error 1.9 mm).
    timed = grinding_metrics(result, gd)["synchronization_max_deg"]
    assert timed >= 1.0 and timed >= 2.0 * stopped
    assert L["tracking_error"][during, 0].max() >= 2.5 * scenario.stop_distance


def test_held_back_the_path_resumes_after_the_push(held_back, skill, scenario):
    start, runs = held_back
    _, result = runs[False]
    t, sigma = result.logs["t"], result.logs["phase"][:, 0]
    resumed = sigma[-1] - np.interp(start + HOLD_FOR, t, sigma)
    assert resumed >= 0.3 * _nominal_phase_advance(skill, scenario, HOLD_AT + HOLD_FOR, HOLD_AT + HOLD_FOR + 0.5)


# ---------------------------------------------------------------------------------------- 5. bad input -------

@pytest.mark.parametrize("text, fragment", [
    ("feed_rat: 0.02\n", "feed_rat"),  # an unknown key
    ("approach: {ofset: 0.01}\n", "ofset"),  # an unknown nested key
    ("plant_config: {time_stepp: 0.001}\n", "time_stepp"),  # an unknown key of Drake's own config
    ("feed_rate: fast\n", "fast"),  # a value of the wrong type
    ("n_basis: 2.5\n", "n_basis"),
    ("visualization: {record_html: maybe}\n", "record_html"),
    ("feed_rate: -0.02\n", "feed_rate"),  # a value out of range
    ("workpiece_error: [0, 0]\n", "workpiece_error"),
    ("gains: {translational_stiffness: -5}\n", "translational_stiffness"),
    ("plant_config: {time_step: 0.003}\n", "control_period"),
    ("push: {start: 2.0, duration: 0.1, force: [0, 0, .nan]}\n", "push.force"),
    ("push: {start: 2.0, duration: -0.1, force: [0, 30, 0]}\n", "push.duration"),
])
def test_a_bad_scenario_file_raises_valueerror_naming_the_file(tmp_path, text, fragment):
    path = tmp_path / "bad_scenario.yaml"
    path.write_text(text)
    with pytest.raises(ValueError) as exc:
        load_scenario(path)
    assert str(path) in str(exc.value)
    assert fragment in str(exc.value)


def test_the_shipped_chamfer_scenario_loads(scenario):
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "diagrams" / "chamfer.yaml"
    if not path.is_file():
        pytest.skip("diagrams/chamfer.yaml is not there")
    sc = load_scenario(path)
    assert sc.demonstration == "synthetic_chamfer" and sc.tool == "pen" and sc.workpiece == "chamfer"
    ratio = sc.control_period / sc.plant_config.time_step
    assert ratio >= 1.0 and ratio == pytest.approx(round(ratio), abs=1e-9)
    assert np.isfinite(sc.stop_distance) and sc.stop_distance > 0.0


def test_a_missing_scenario_file_raises_valueerror(tmp_path):
    with pytest.raises(ValueError, match="nope.yaml"):
        load_scenario(tmp_path / "nope.yaml")


def test_a_good_scenario_file_loads_its_values(tmp_path):
    path = tmp_path / "good.yaml"
    path.write_text("feed_rate: 0.03\nworkpiece_error: [0, 0, -0.005]\n"
                    "push: {start: 2.5, duration: 0.1, force: [0, 30, 0]}\nstop_distance: .inf\n")
    sc = load_scenario(path)
    assert sc.feed_rate == 0.03 and sc.workpiece_error == [0.0, 0.0, -0.005]
    assert sc.push.force == [0.0, 30.0, 0.0] and sc.stop_distance == np.inf
    assert sc.n_basis == Scenario().n_basis  # untouched fields keep their defaults


def test_an_unreachable_start_raises_before_any_simulation(tmp_path, monkeypatch):
    path = tmp_path / "far.yaml"
    path.write_text("workpiece_position: [1.5, 0.0, 0.0]\n")
    sc = load_scenario(path)
    skill = skill_from_scenario(sc)  # the demonstration is at the (unreachable) workpiece

    def no_simulator(*args, **kwargs):
        raise AssertionError("a Simulator was created for an unreachable scenario")

    monkeypatch.setattr(simulation_module, "Simulator", no_simulator)
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="cannot reach"):
        build_grinding_diagram(sc, skill)
    assert time.perf_counter() - t0 < 5.0  # measured 0.1 s: inverse kinematics only, no simulation


def test_an_unfitted_skill_raises_valueerror(scenario):
    with pytest.raises(ValueError, match="fitted"):
        build_grinding_diagram(scenario, GrindingSkill(scenario.n_basis))


def test_a_bad_duration_raises_valueerror(nominal):
    gd, _ = nominal
    for bad in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="duration"):
            simulate(gd, duration=bad)


# ------------------------------------------------------------------------------------------------ 6. CLI -------

def test_cli_simulate_writes_metrics_and_plots(tmp_path, capsys):
    from geodmp_drake.cli import main

    yaml = tmp_path / "short.yaml"
    yaml.write_text("duration: 2.5\nvisualization: {meshcat: false, record_html: false}\n")
    out = tmp_path / "report"
    assert main(["simulate", str(yaml), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "contact_fraction" in printed and str(out) in printed
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["simulated_s"] == pytest.approx(2.5)
    assert metrics["contact_fraction"] >= 0.99
    assert np.isfinite(metrics["force_rms_error_pct"]) and metrics["force_rms_error_pct"] <= 5.0
    assert sorted(metrics["plots"]) == ["force.png", "orientation_error.png", "path.png", "phase.png"]
    for name in metrics["plots"]:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name
    assert not (out / "replay.html").exists()


@pytest.mark.parametrize("text, fragment", [("feed_rat: 0.02\n", "{path}"),
                                            ("workpiece_position: [1.5, 0.0, 0.0]\n", "cannot reach")],
                         ids=["typo", "unreachable"])
def test_cli_simulate_bad_scenario_exits_2_with_a_message(tmp_path, capsys, text, fragment):
    from geodmp_drake.cli import main

    yaml = tmp_path / "bad.yaml"
    yaml.write_text(text)
    out = tmp_path / "report"
    assert main(["simulate", str(yaml), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("geodmp-drake simulate: error: ") and fragment.format(path=yaml) in err
    assert "Traceback" not in err
    assert not (out / "metrics.json").exists()
