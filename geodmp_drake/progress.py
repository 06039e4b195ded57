"""A terminal progress bar for a running simulation (tqdm): simulated time of the planned duration, the phase
reached and the real-time factor so far.

    progress = SimulationProgress(duration, phase=lambda: float(port.Eval(ctx)[0]))
    if progress.shown:                           # not on a pipe or in a log: no Python call per step then
        simulator.set_monitor(progress.monitor)  # called after every simulator step; cheap between redraws
    ...
    progress.close()

The bar appears only after ``delay`` seconds of wall time (short runs print nothing) and, by default, only when
the output is a terminal (tqdm's rule), so logs and pipes stay clean.
"""
from __future__ import annotations

import sys
import time

import numpy as np
from tqdm import tqdm

__all__ = ["SimulationProgress"]


class SimulationProgress:
    """Progress of a simulation to ``duration`` [s] simulated (the bar grows if the run is extended).

    phase : a callable returning the phase ``sigma`` now (or None: not shown).  file : where to draw (stderr);
    disable : None = only on a terminal; delay [s of wall time] before the bar appears; redraw : simulated
    seconds between updates; mininterval : wall seconds between redraws.
    """

    def __init__(self, duration: float, phase=None, *, file=None, disable: bool | None = None, delay: float = 3.0,
                 redraw: float = 0.1, mininterval: float = 0.2):
        if not np.isfinite(duration) or duration <= 0.0:
            raise ValueError(f"duration: expected a finite time > 0 s, got {duration}")
        if not np.isfinite(redraw) or redraw <= 0.0:
            raise ValueError(f"redraw: expected a finite time > 0 s, got {redraw}")
        self._phase, self._redraw = phase, float(redraw)
        self._bar = tqdm(total=float(duration), file=file if file is not None else sys.stderr, disable=disable,
                         delay=delay, mininterval=mininterval, leave=False, dynamic_ncols=True, desc="simulating",
                         bar_format="{desc} {bar} {n:.1f}/{total:.1f} s{postfix}")
        self._t0 = None
        self._wall0 = None
        self._next = 0.0
        self.last = {}

    @property
    def shown(self) -> bool:
        """Whether the bar can appear at all (False when disabled, e.g. the output is not a terminal): without it
        the simulator needs no monitor, which would be a Python call on every step."""
        return not self._bar.disable

    def monitor(self, context):
        """For ``Simulator.set_monitor``: draw at most once per ``redraw`` simulated seconds."""
        t = context.get_time()
        if t >= self._next:
            self.update(t)
        return None

    def update(self, t: float) -> dict:
        """Draw the state at simulated time ``t``; returns it (``t``, ``sigma``, ``real_time_factor``)."""
        now = time.perf_counter()
        if self._t0 is None:
            self._t0, self._wall0 = t, now
        self._next = t + self._redraw
        wall = now - self._wall0
        rtf = (t - self._t0) / wall if wall > 0.0 else float("nan")
        sigma = float(self._phase()) if self._phase is not None else float("nan")
        self.last = {"t": t, "sigma": sigma, "real_time_factor": rtf}
        if t > self._bar.total:
            self._bar.total = t
        parts = []
        if np.isfinite(sigma):
            parts.append(f"phase {sigma:.3f}")
        if np.isfinite(rtf):
            parts.append(f"{rtf:.2f}x real time")
        self._bar.set_postfix_str(", ".join(parts), refresh=False)
        self._bar.update(t - self._bar.n)
        return self.last

    def close(self) -> None:
        self._bar.close()
