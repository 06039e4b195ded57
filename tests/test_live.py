"""The live meshcat run without a browser: controls wired to the diagram and logged, the lines and the camera,
the progress bar, the real-time target, the next free port and the serve-until-stopped loop."""
from __future__ import annotations

import dataclasses as dc
import io
import threading
import _thread

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.systems.analysis import Simulator  # noqa: E402

from geodmp_drake.diagram import build_grinding_diagram  # noqa: E402
from geodmp_drake.live import (STOP_BUTTON, control_events, format_events, open_live_meshcat,  # noqa: E402
                               realtime_note, serve_until_stopped, set_realtime_rate)
from geodmp_drake.progress import SimulationProgress  # noqa: E402
from geodmp_drake.runner import skill_from_scenario  # noqa: E402
from geodmp_drake.scenario import Push, Scenario  # noqa: E402
from geodmp_drake.simulation import make_meshcat, simulate  # noqa: E402
from geodmp_drake.systems.live_controls import FEED_SLIDER, FORCE_SLIDER, PushAgainstFeed  # noqa: E402
from geodmp_drake.viewer import PATH_COLORS, camera_pose  # noqa: E402

SEGMENT = 0.6  # [s] of grinding after the approach


@pytest.fixture(scope="module")
def scenario():
    return Scenario()


@pytest.fixture(scope="module")
def skill(scenario):
    return skill_from_scenario(scenario)


@pytest.fixture(scope="module")
def meshcat():
    return make_meshcat()


def _logs(gd, ctx):
    return {name: lg.FindLog(ctx).data().T.copy() for name, lg in gd.loggers.items()} | {
        "t": gd.loggers["phase"].FindLog(ctx).sample_times().copy()}


@pytest.mark.drake
def test_untouched_controls_change_nothing_and_the_paths_are_drawn(scenario, skill, meshcat):
    plain = build_grinding_diagram(scenario, skill)
    live = build_grinding_diagram(scenario, skill, meshcat=meshcat, live_controls=True)
    duration = plain.grinding_start + SEGMENT
    a, b = simulate(plain, duration), simulate(live, duration)
    for name in ("measured_pose", "desired_force", "phase", "torque"):
        np.testing.assert_array_equal(a.logs[name], b.logs[name], err_msg=name)
    assert control_events(b.logs["t"], b.logs["live_controls"]) == []
    for path, _, _ in PATH_COLORS.values():
        assert meshcat.HasPath(path), path
    # The tool track follows the measured TCP: its last point is where the tool ended.
    track = live.viewer.track.points
    assert len(track) > 0.9 * duration * 32
    assert np.linalg.norm(track[-1] - b.logs["measured_pose"][-1, :3]) < 1e-3
    # Framed on the work: the camera looks at the centre of the commanded path from within 1 m.
    lo, hi = live.rollout.position.min(axis=0), live.rollout.position.max(axis=0)
    np.testing.assert_allclose(live.viewer.target, 0.5 * (lo + hi))
    assert 0.25 < np.linalg.norm(live.viewer.camera - live.viewer.target) < 1.0


@pytest.mark.drake
def test_feed_and_force_sliders_act_on_the_run_and_are_logged(scenario, skill, meshcat):
    gd = build_grinding_diagram(scenario, skill, meshcat=meshcat, live_controls=True)
    sim = Simulator(gd.diagram)
    ctx = sim.get_mutable_context()
    gd.plant.SetPositions(gd.plant.GetMyMutableContextFromRoot(ctx), gd.station.iiwa, gd.q0)
    sim.Initialize()
    t_change = gd.grinding_start + 0.3
    sim.AdvanceTo(t_change)
    meshcat.SetSliderValue(FEED_SLIDER, 10.0)  # half the scenario's 20 mm/s
    meshcat.SetSliderValue(FORCE_SLIDER, 1.5)
    sim.AdvanceTo(t_change + 1.0)
    meshcat.SetSliderValue(FEED_SLIDER, 20.0)
    meshcat.SetSliderValue(FORCE_SLIDER, 1.0)
    logs = _logs(gd, ctx)
    events = control_events(logs["t"], logs["live_controls"])
    changed = {(e["control"], e["from"], e["to"]) for e in events}
    assert changed == {("feed_rate_m_s", 0.02, 0.01), ("force_scale", 1.0, 1.5)}
    assert all(t_change <= e["t"] <= t_change + 0.06 for e in events)  # polled every 0.05 s
    t, rate, force = logs["t"], logs["phase"][:, 1], logs["desired_force"][:, 0]
    after = t > t_change + 0.5  # the phase has slowed to the new rate, the force followed its command
    integ = skill.phase_integrator(gd.rollout, scenario.feed_rate, scenario.max_angular_rate,
                                   scenario.max_acceleration, scenario.stop_distance)
    admissible = np.interp(logs["phase"][after, 0], integ.sigma, integ.profile)  # at the scenario's feed rate
    assert 0.45 < np.median(rate[after] / admissible) < 0.52
    learned = np.array([gd.rollout.at(s)["force"] for s in logs["phase"][after, 0]]) * scenario.force_scale
    # rtol 2e-5: the phase map is applied node by node offline, at the phase online (interpolation order)
    np.testing.assert_allclose(force[after], 1.5 * learned, rtol=2e-5)
    text = format_events(events)
    assert "feed rate   20 mm/s -> 10 mm/s" in text and "force scale 1 -> 1.5" in text


@pytest.mark.drake
def test_push_acts_against_the_feed_at_the_tcp_beside_a_scheduled_push(scenario, skill, meshcat):
    scheduled = dc.replace(scenario, push=Push(start=2.0, duration=0.1, force=[0.0, 30.0, 0.0]))
    gd = build_grinding_diagram(scheduled, skill, meshcat=meshcat, live_controls=True)
    names = {s.get_name() for s in gd.diagram.GetSystems()}
    assert {"push", "live_push", "applied_forces"} <= names  # both pushes reach the plant
    with pytest.raises(ValueError, match="live_controls: expected a meshcat"):
        build_grinding_diagram(scenario, skill, live_controls=True)
    push = PushAgainstFeed(gd.station.tcp_frame)
    ctx = push.CreateDefaultContext()
    push.GetInputPort("tangent").FixValue(ctx, [0.0, 1.0, 0.0])
    push.GetInputPort("push_force").FixValue(ctx, [0.0])
    assert push.GetOutputPort("spatial_forces").Eval(ctx) == []
    push.GetInputPort("push_force").FixValue(ctx, [5.0])
    (f,) = push.GetOutputPort("spatial_forces").Eval(ctx)
    np.testing.assert_allclose(f.F_Bq_W.translational(), [0.0, -5.0, 0.0])
    np.testing.assert_allclose(f.p_BoBq_B, gd.station.tcp_frame.GetFixedPoseInBodyFrame().translation())


def test_control_events_lists_each_change():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    c = np.array([[0.02, 1, 0, 0], [0.02, 1, 5, 1], [0.02, 1, 5, 1], [0.03, 1, 0, 0]], dtype=float)
    ev = control_events(t, c)
    assert [(e["t"], e["control"], e["from"], e["to"]) for e in ev] == [
        (0.1, "push_N", 0.0, 5.0), (0.1, "paused", 0.0, 1.0), (0.3, "feed_rate_m_s", 0.02, 0.03),
        (0.3, "push_N", 5.0, 0.0), (0.3, "paused", 1.0, 0.0)]
    with pytest.raises(ValueError, match="controls: expected shape"):
        control_events(t, c[:, :3])


def test_progress_bar_shows_time_phase_and_real_time_factor():
    out = io.StringIO()
    sigma = [0.0]
    bar = SimulationProgress(10.0, lambda: sigma[0], file=out, disable=False, delay=0.0, mininterval=0.0)
    bar.update(0.0)
    sigma[0] = 0.5
    state = bar.update(5.0)
    assert state["sigma"] == 0.5 and state["real_time_factor"] > 0.0
    bar.update(12.0)  # an extended run: the bar grows instead of overflowing
    bar.close()
    text = out.getvalue()
    assert "5.0/10.0 s" in text and "phase 0.500" in text and "x real time" in text and "12.0/12.0 s" in text
    with pytest.raises(ValueError, match="duration"):
        SimulationProgress(float("nan"))


def test_realtime_rate_default_and_note():
    sc = Scenario()
    assert set_realtime_rate(sc, None, live=False) == 0.0
    assert set_realtime_rate(sc, None, live=True) == 1.0
    assert set_realtime_rate(Scenario(), 0.5, live=True) == 0.5
    with pytest.raises(ValueError, match="realtime_rate"):
        set_realtime_rate(Scenario(), -1.0, live=True)
    assert realtime_note(0.99, 1.0) is None and realtime_note(3.0, 0.0) is None
    assert "ran as fast as it could" in realtime_note(0.7, 1.0)


def test_camera_pose_refuses_no_points():
    with pytest.raises(ValueError, match="points"):
        camera_pose(np.zeros((0, 3)))


@pytest.mark.drake
def test_a_second_live_run_takes_the_next_free_port_and_says_so():
    lines = []
    first = open_live_meshcat(1.0, printer=lines.append)
    second = open_live_meshcat(1.0, printer=lines.append)
    assert second.port() != first.port()
    assert f":{second.port()}" in lines[1] and "in use" in lines[1] and "1 x real time" in lines[1]


@pytest.mark.drake
def test_serving_ends_on_ctrl_c():
    lines = []
    mc = open_live_meshcat(printer=lines.append)
    assert mc.GetButtonClicks(STOP_BUTTON) == 0
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        assert serve_until_stopped(mc, poll=0.02, printer=lines.append) == "interrupt"
    finally:
        timer.cancel()
    assert "still serving" in lines[-2] and "Ctrl-C" in lines[-2] and lines[-1] == "meshcat: stopped (Ctrl-C)"


def test_phase_rate_scale_pauses_and_scales_the_phase():
    from geodmp_drake.timing import PhaseIntegrator

    integ = PhaseIntegrator(np.linspace(0.0, 1.0, 11), np.full(11, 0.1), acceleration=0.5, stop_distance=np.inf)
    s, r = 0.2, 0.1
    s, r, _ = integ.step(s, r, 0.0, 0.01, rate_scale=0.5)
    assert r == pytest.approx(0.05)  # braking is 10x the acceleration: one step down
    for _ in range(5):
        s, r, _ = integ.step(s, r, 0.0, 0.01, rate_scale=0.0)
    held = s
    s, r, _ = integ.step(s, r, 0.0, 0.01, rate_scale=-1.0)  # a negative scale is a pause, never a reversal
    assert r == 0.0 and s == held
    s, r, _ = integ.step(s, r, 0.0, 0.01, rate_scale=1.0)
    assert r == pytest.approx(0.005) and s > held  # resumes at the acceleration limit


def test_live_controls_refuse_bad_input(meshcat):
    from geodmp_drake.systems.live_controls import LiveControls

    with pytest.raises(ValueError, match="meshcat: expected a pydrake Meshcat"):
        LiveControls(None, 0.02)
    with pytest.raises(ValueError, match="feed_rate: expected a finite value > 0, got nan"):
        LiveControls(meshcat, float("nan"))
    with pytest.raises(ValueError, match="announce: expected a callable taking one line or None, got str"):
        LiveControls(meshcat, 0.02, announce="print")
