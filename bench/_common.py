"""Helpers shared by the benchmarks in this folder (not part of the library).

Everything here is plain bookkeeping: command-line options, JSON/table output, sampling a time series at
other times, combining a time-based orientation baseline with the skill's AL-DMP position the way
:func:`geodmp_drake.cli.reproduce` does, and the along-path arc length of a projection.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from geodmp_drake import quaternion as quat

SEED = 0
HONEST_YARDSTICK = ("Baselines (Quat-DMP, Riemannian DMP, CartesianDMP) are fitted to the same smoothed demonstration "
                    "the skill uses (GrindingSkill.smoothed(demo): smooth() at the skill's time constant), which is the "
                    "honest yardstick: every method sees the same data, none has to fight raw sensor noise alone.")


def parser(description: str) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"),
                    help="output folder for the JSON (and PNG) results (default bench/results)")
    ap.add_argument("--quick", action="store_true", help="fewer configurations (used by the smoke test)")
    return ap


def seed_everything(seed: int = SEED) -> None:
    np.random.seed(seed)
    os.environ.setdefault("PYTHONHASHSEED", str(seed))


_FINGERPRINT_AT_IMPORT: dict | None = None


def environment() -> dict:
    """Versions, machine and the library fingerprint (with a flag if geodmp_drake changed while this ran)."""
    import scipy

    env = {"python": sys.version.split()[0], "numpy": np.__version__, "scipy": scipy.__version__,
           "platform": platform.platform(), "cpus": os.cpu_count()}
    env.update(library_fingerprint())
    if _FINGERPRINT_AT_IMPORT is not None:
        env["library_changed_during_run"] = (_FINGERPRINT_AT_IMPORT["geodmp_drake_core_sha256"]
                                             != env["geodmp_drake_core_sha256"])
    try:
        import movement_primitives

        env["movement_primitives"] = getattr(movement_primitives, "__version__", "?")
    except ImportError:
        env["movement_primitives"] = None
    return env


CORE_MODULES = ("__init__", "quaternion", "demonstration", "smoothing", "resampling", "phase", "timing", "metrics",
                "synthetic", "skill", "time_skill", "cli", "surface", "surface_fields", "surface_grid",
                "surface_support", "surface_paths", "surface_io", "orientation_field", "orientation_grid",
                "synthetic_surfaces", "validation")


def library_fingerprint() -> dict:
    """Which library code produced the numbers: git HEAD, whether geodmp_drake/ has local edits, and a content hash
    of the learning-core modules the benchmarks use (CORE_MODULES + primitives/; the Drake modules are left out)."""
    import hashlib
    import subprocess

    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    pkg = root / "geodmp_drake"
    core = [pkg / f"{m}.py" for m in CORE_MODULES] + sorted((pkg / "primitives").glob("*.py"))
    for f in core:
        if not f.is_file():
            continue
        h.update(f.relative_to(root).as_posix().encode())
        h.update(f.read_bytes())
    out = {"geodmp_drake_core_sha256": h.hexdigest()[:16]}
    try:
        out["git_head"] = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True,
                                         text=True, timeout=10).stdout.strip() or None
        st = subprocess.run(["git", "status", "--porcelain", "--", *(f.relative_to(root).as_posix() for f in core)],
                            cwd=root, capture_output=True, text=True, timeout=10).stdout
        out["core_locally_modified"] = sorted(line[3:] for line in st.splitlines() if line.strip())
    except (OSError, subprocess.SubprocessError):
        out["git_head"] = None
    return out


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return x


def write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh:
        json.dump(_jsonable(data), fh, indent=1, allow_nan=False)
        fh.write("\n")


def table(rows: list[dict], columns: list[tuple[str, str, str]]) -> str:
    """Format ``rows`` as a text table; ``columns`` = (key, header, format)."""
    cells = [[h for _, h, _ in columns]]
    for r in rows:
        line = []
        for k, _, f in columns:
            v = r.get(k)
            if v is None:
                line.append("-")
            elif isinstance(v, str):
                line.append(v)
            else:
                line.append(format(v, f))
        cells.append(line)
    widths = [max(len(c[i]) for c in cells) for i in range(len(columns))]
    out = []
    for j, c in enumerate(cells):
        out.append("  ".join(s.rjust(w) for s, w in zip(c, widths)))
        if j == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)


def sample_quaternions(t_src: np.ndarray, q_src: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Slerp the series ``q_src`` at times ``t_src`` onto ``t``, holding the end values outside the range."""
    q_src = quat.make_continuous(q_src)
    tt = np.clip(t, t_src[0], t_src[-1])
    k = np.clip(np.searchsorted(t_src, tt, side="right") - 1, 0, len(t_src) - 2)
    a = np.clip((tt - t_src[k]) / (t_src[k + 1] - t_src[k]), 0.0, 1.0)
    return quat.slerp(q_src[k], q_src[k + 1], a)


def sample_vectors(t_src: np.ndarray, v_src: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Linear interpolation of (K, D) values, holding the end values outside the range."""
    return np.column_stack([np.interp(t, t_src, v_src[:, i]) for i in range(v_src.shape[1])])


def combine_with_position(run, t_base: np.ndarray, q_base: np.ndarray, dt: float):
    """A time-based orientation on its own clock + the skill's AL-DMP position on the shared phase.

    Mirrors :func:`geodmp_drake.cli.reproduce`: both start at t = 0, the shorter one holds its last value until
    the longer one ends.  Returns ``t, position, quaternion`` on a grid of step ``dt``.
    """
    n = max(int(round(t_base[-1] / dt)), int(round(run.t[-1] / dt))) + 1
    tt = np.arange(n) * dt
    return tt, sample_vectors(run.t, run.position, tt), sample_quaternions(t_base, q_base, tt)


def cartesian_dmp(sm, n_basis: int, duration: float, dt: float):
    """movement_primitives' ``CartesianDMP`` as a user runs it: ``imitate`` on the (smoothed) demonstration as
    recorded, its time axis scaled uniformly to ``duration``, then ``open_loop()`` at ``dt`` with its defaults
    (one time phase for position and orientation).  Returns ``t, position, quaternion``."""
    from movement_primitives.dmp import CartesianDMP

    dmp = CartesianDMP(execution_time=duration, dt=dt, n_weights_per_dim=n_basis)
    t = (sm.t - sm.t[0]) * (duration / sm.duration)
    dmp.imitate(t, np.hstack([sm.position, sm.quaternion]))
    t_out, y = dmp.open_loop()
    return t_out, y[:, :3], quat.normalize(y[:, 3:])


def have_movement_primitives() -> bool:
    try:
        import movement_primitives.dmp  # noqa: F401
    except ImportError:
        return False
    return True


def cumulative_arc_length(position: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(position, axis=0), axis=1))])


def progress_to_arc_length(arc: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Arc length at fractional vertex indices ``idx`` of a polyline whose cumulative arc length is ``arc``."""
    return np.interp(idx, np.arange(len(arc)), arc)


class Stopwatch:
    def __init__(self):
        self.t0 = time.perf_counter()

    def __call__(self) -> float:
        return time.perf_counter() - self.t0


_FINGERPRINT_AT_IMPORT = library_fingerprint()


def chamfer_experiment_case(span: float):
    """The chamfer experiment's scenario (``diagrams/experiment_chamfer.yaml``) on the practiced operator's
    demonstration (written to a temporary CSV), run for ``span`` simulated seconds, and its fitted skill:
    ``(scenario, skill)``, what the removal benchmarks time."""
    import dataclasses as dc
    import tempfile

    from geodmp_drake.demonstration import write_csv
    from geodmp_drake.experiments.chamfer import SCENARIO, practiced_operator_demonstration
    from geodmp_drake.removal_sinks import edge_geometry
    from geodmp_drake.runner import skill_from_scenario
    from geodmp_drake.scenario import load_scenario

    base = load_scenario(SCENARIO)
    csv = Path(tempfile.mkdtemp()) / "demo.csv"
    write_csv(csv, practiced_operator_demonstration(edge_geometry(base.workpiece), base.workpiece_position))
    sc = dc.replace(base, demonstration=str(csv), duration=span)
    return sc, skill_from_scenario(sc)


# ------------------------------------------------------------------ diagrams in processes of their own, in lockstep

class Lockstep:
    """Simulators in fresh spawned processes (one diagram per heap), advanced in lockstep chunks.

        with Lockstep(worker, [(args of one), (args of another)]) as ls:
            cpu = ls.advance(t0, t1, chunk, k)        # thread CPU [s] per worker over (t0, t1]
            reply = ls.ask(i, ("name", ...))          # a worker's own request

    ``worker(conn, *args)`` builds its simulator, sends "ready" and then calls :func:`serve_lockstep`.  Leaving the
    block ends every worker (a dead one's error is what the parent saw) and joins them.
    """

    def __init__(self, worker, arg_tuples: list[tuple], ready_timeout: float = 600.0):
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        self.procs, self.conns = [], []
        for args in arg_tuples:
            parent, child = ctx.Pipe()
            proc = ctx.Process(target=worker, args=(child, *args))
            proc.start()
            self.procs.append(proc)
            self.conns.append(parent)
        self._timeout = ready_timeout

    def __enter__(self) -> "Lockstep":
        try:
            for i, conn in enumerate(self.conns):
                if not conn.poll(self._timeout) or conn.recv() != "ready":
                    raise RuntimeError(f"lockstep: worker {i} did not get ready")
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc) -> None:
        for conn in self.conns:
            try:
                conn.send(None)
            except OSError:  # that worker has already died
                pass
        for proc in self.procs:
            proc.join(60)

    def ask(self, i: int, message):
        self.conns[i].send(message)
        return self.conns[i].recv()

    def advance(self, t0: float, t1: float, chunk: float, k: int = 0, count_after: float | None = None) -> list:
        """Every worker advanced as :func:`advance_in_turn` does; each one's thread CPU [s]."""
        return advance_in_turn(self.ask, len(self.conns), t0, t1, chunk, k, count_after)


def advance_in_turn(advance, count: int, t0: float, t1: float, chunk: float, k: int = 0,
                    count_after: float | None = None) -> list:
    """``count`` simulators advanced from ``t0`` to ``t1`` in ``chunk`` pieces, one after the other: ``advance(i,
    t)`` moves simulator i to t and returns the CPU time [s] it took.  Which one goes first rotates with the chunk
    and with ``k``; each one's CPU is summed over the chunks that end after ``count_after`` (default: all)."""
    cpu, t, n = [0.0] * count, t0, 0
    while t < t1 - 1e-9:
        t, n = min(t1, t + chunk), n + 1
        for j in range(count):
            i = (n + k + j) % count
            dt = advance(i, t)
            if count_after is None or t > count_after + 1e-9:
                cpu[i] += dt
    return cpu


def timed_advance(sims: list):
    """``advance(i, t)`` for :func:`advance_in_turn` over simulators in this process (thread CPU [s])."""
    def advance(i: int, t: float) -> float:
        c0 = time.thread_time()
        sims[i].AdvanceTo(t)
        return time.thread_time() - c0
    return advance


def serve_lockstep(conn, sim, handlers: dict | None = None) -> None:
    """A :class:`Lockstep` worker's loop: a float t advances ``sim`` to t and answers with that chunk's thread CPU
    [s]; a tuple ``(name, *args)`` answers with ``handlers[name](*args)``; None ends it."""
    while (message := conn.recv()) is not None:
        if isinstance(message, tuple):
            conn.send(handlers[message[0]](*message[1:]))
            continue
        conn.send(timed_advance([sim])(0, message))
