"""The live meshcat page's controls as signals of the running diagram.

:class:`LiveControls` polls the page's sliders and buttons (feed rate, force scale, push force; push the tool,
pause / resume the phase); :class:`ScaledForce` applies the force scale to the force RBF's output and
:class:`PushAgainstFeed` turns the push into a force on the tool.  Wired by
:func:`geodmp_drake.viewer.add_live_controls`.
"""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

__all__ = ["LiveControls", "ScaledForce", "PushAgainstFeed", "CONTROL_COLUMNS",
           "FEED_SLIDER", "FORCE_SLIDER", "PUSH_SLIDER", "PUSH_BUTTON", "PAUSE_BUTTON"]

FEED_SLIDER = "feed rate [mm/s]"
FORCE_SLIDER = "force scale"
PUSH_SLIDER = "push force [N]"
PUSH_BUTTON = "Push the tool (against the feed)"
PAUSE_BUTTON = "Pause / resume the phase"
# Columns of the ``controls`` output (and of the ``live_controls`` log): what the controls set at each instant.
CONTROL_COLUMNS = ("feed_rate_m_s", "force_scale", "push_N", "paused")


class LiveControls(LeafSystem):
    """Sliders and buttons in the meshcat page, read every ``period`` seconds of simulated time.

    Sliders: feed rate [mm/s] (from 1/20 of ``feed_rate`` to twice it), force scale (0.25-2, multiplies the learned
    force on top of the scenario's ``force_scale``) and push force [N] (0-30).  Buttons: push the tool for
    ``push_duration`` seconds against the feed; pause / resume the phase (each click toggles; key ``P`` too).
    Clicks count from the construction of this system (one system per run: a click made while the diagram is
    still being built or initialized acts at the first poll).  ``announce`` (a callable taking one line, or None)
    is told each button's effect when the poll sees it (``phase paused at t = 2.25 s``, ``push of 5 N ...``).

    Output ports (state ports, updated at ``period``)
        rate_scale (1): feed-rate slider / ``feed_rate``, 0 while paused (for GeodesicPhase's ``rate_scale``).
        force_scale (1); push_force (1): the push's magnitude [N] while it acts, else 0.
        controls (4): ``CONTROL_COLUMNS``: feed rate [m/s], force scale, push [N], paused (0/1), for the log.
    """

    def __init__(self, meshcat: Meshcat, feed_rate: float, *, period: float = 0.05, push_duration: float = 0.5,
                 announce=None):
        super().__init__()
        if not isinstance(meshcat, Meshcat):
            raise ValueError(f"meshcat: expected a pydrake Meshcat, got {type(meshcat).__name__}")
        if announce is not None and not callable(announce):
            raise ValueError(f"announce: expected a callable taking one line or None, got {type(announce).__name__}")
        self._announce = announce
        for name, v in (("feed_rate", feed_rate), ("period", period), ("push_duration", push_duration)):
            if not np.isfinite(v) or v <= 0.0:
                raise ValueError(f"{name}: expected a finite value > 0, got {v}")
        self._mc, self._feed0 = meshcat, float(feed_rate)
        self._push_duration = float(push_duration)
        mm = 1e3 * self._feed0
        for name, lo, hi, step, value in ((FEED_SLIDER, mm / 20.0, 2.0 * mm, mm / 20.0, mm),
                                          (FORCE_SLIDER, 0.25, 2.0, 0.05, 1.0),
                                          (PUSH_SLIDER, 0.0, 30.0, 1.0, 5.0)):
            if name in meshcat.GetSliderNames():
                meshcat.DeleteSlider(name)
            meshcat.AddSlider(name, lo, hi, step, value)
        meshcat.AddButton(PUSH_BUTTON)
        meshcat.AddButton(PAUSE_BUTTON, "KeyP")
        self._rate = self.DeclareDiscreteState([1.0])
        self._force = self.DeclareDiscreteState([1.0])
        self._push = self.DeclareDiscreteState([0.0])
        self._controls = self.DeclareDiscreteState([self._feed0, 1.0, 0.0, 0.0])
        # Book-keeping: [time the current push ends, push clicks seen, pause clicks seen].
        self._book = self.DeclareDiscreteState([-np.inf, 0.0, 0.0])
        self.DeclarePeriodicDiscreteUpdateEvent(float(period), 0.0, self._poll)
        self.DeclareStateOutputPort("rate_scale", self._rate)
        self.DeclareStateOutputPort("force_scale", self._force)
        self.DeclareStateOutputPort("push_force", self._push)
        self.DeclareStateOutputPort("controls", self._controls)

    def _poll(self, context, state):
        t = context.get_time()
        push_until, push_seen, pause_seen = context.get_discrete_state(self._book).get_value()
        paused = bool(context.get_discrete_state(self._controls).get_value()[3])
        feed = 1e-3 * self._mc.GetSliderValue(FEED_SLIDER)
        force = self._mc.GetSliderValue(FORCE_SLIDER)
        push_clicks = self._mc.GetButtonClicks(PUSH_BUTTON)
        pause_clicks = self._mc.GetButtonClicks(PAUSE_BUTTON)
        if (pause_clicks - pause_seen) % 2 == 1:
            paused = not paused
            self._say(f"phase {'paused' if paused else 'resumed'} at t = {t:.2f} s")
        pushed = push_clicks > push_seen
        if pushed:
            push_until = t + self._push_duration
        push = self._mc.GetSliderValue(PUSH_SLIDER) if t < push_until else 0.0
        if pushed:
            self._say(f"push of {push:g} N against the feed at t = {t:.2f} s for {self._push_duration:g} s")
        state.get_mutable_vector(self._rate).SetAtIndex(0, 0.0 if paused else feed / self._feed0)
        state.get_mutable_vector(self._force).SetAtIndex(0, force)
        state.get_mutable_vector(self._push).SetAtIndex(0, push)
        state.get_mutable_vector(self._controls).SetFromVector([feed, force, push, float(paused)])
        state.get_mutable_vector(self._book).SetFromVector([push_until, push_clicks, pause_clicks])

    def _say(self, line: str) -> None:
        if self._announce is not None:
            self._announce(f"live controls: {line}")


class ScaledForce(LeafSystem):
    """``force`` (1) x ``scale`` (1) -> ``force`` (1): the live force scale on the learned force."""

    def __init__(self):
        super().__init__()
        self._f = self.DeclareVectorInputPort("force", 1)
        self._s = self.DeclareVectorInputPort("scale", 1)
        self.DeclareVectorOutputPort("scaled_force", 1, self._calc, {self._f.ticket(), self._s.ticket()})

    def _calc(self, context, out: BasicVector):
        out.SetAtIndex(0, float(self._f.Eval(context)[0]) * float(self._s.Eval(context)[0]))


class PushAgainstFeed(LeafSystem):
    """A force of ``push_force`` [N] on the tool at its TCP, against the path direction ``tangent`` (3, unit; from the
    AL-DMP).  Output ``spatial_forces`` for the plant's applied-spatial-force input (empty while the push is 0)."""

    def __init__(self, tcp_frame):
        super().__init__()
        self._body = tcp_frame.body().index()
        self._p = tcp_frame.GetFixedPoseInBodyFrame().translation()
        self._mag = self.DeclareVectorInputPort("push_force", 1)
        self._tangent = self.DeclareVectorInputPort("tangent", 3)
        self.DeclareAbstractOutputPort("spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                                       self._calc, {self._mag.ticket(), self._tangent.ticket()})

    def _calc(self, context, out):
        mag = float(self._mag.Eval(context)[0])
        if mag <= 0.0:
            out.set_value([])
            return
        f = ExternallyAppliedSpatialForce()
        f.body_index = self._body
        f.p_BoBq_B = self._p
        f.F_Bq_W = SpatialForce(np.zeros(3), -mag * np.asarray(self._tangent.Eval(context)))
        out.set_value([f])
