"""What limits the skill's fit of the chamfer at N = 30 bases, and what each lever on it buys.

    PYTHONPATH=. python bench/fit_floor.py [--out DIR] [--quick]

The *fit floor* is the skill fitted to the noise-free intended chamfer motion itself (``chamfer_demonstration``
without noise; the truth of bench/repeats.py), executed at 20 mm/s and scored at the tool's own position against
that truth: no averaging of repeats can get below it.  Two parts:

1. **Decomposition** of the floor's largest orientation error (N = 30 and 60): where it sits (distance from the
   nearest leg / half-circle junction along the tool path) and what it is made of at that phase: the smoothed,
   length-resampled samples against the truth (the low-pass), the orientation primitive against those samples at
   the same ``sigma`` (its forcing term's representation error), and the position primitive's offset along the
   path at that ``sigma`` times the truth's turn rate there (a position that runs ahead or behind is compared with
   the orientation of another place); the same rollout with the samples' position or the samples' orientation
   substituted isolates each part; with and without the phase map (``SkillConfig.synchronize``,
   :mod:`geodmp_drake.phase_sync`), which removes the position part.
2. **Levers**, each a variant of the default skill measured on three cases: the floor (N = 30, 60); the noisy
   chamfer of bench/orientation_accuracy.py (five seeds, constant feed; errors against the variant's own smoothed,
   resampled demonstration as there, with the ``time`` arm on the same yardstick for the issue's targets); and
   the repeats of bench/repeats.py (one demonstration against five, against the truth).  Variants (of the
   default, phase map and kinks included): the phase map off (the skill before it), the orientation's kink
   columns off (:mod:`geodmp_drake.primitives.kinks`; the variants that replace the basis run without them too,
   they are alternatives to it), the smoothing
   time constant, ``length_scale``, the basis width, the basis centres placed by where the forcing target changes
   fastest or by hand at the two junctions (the one place the floor's maximum sits), the forcing term fitted to the
   trajectory it produces instead of to the forcing target, the phase speed low-passed in time (no kink in
   ``|dp/dsigma|`` at the junctions), a finer ``sigma`` grid, and for several demonstrations a shorter low-pass
   on each member.  These variants live here, not in the library: none of them passed the checks a default must
   pass.

Writes ``fit_floor.json``.
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import lfilter

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

from geodmp_drake import quaternion as quat  # noqa: E402
from geodmp_drake.metrics import PathReference, motion_errors, orientation_error_at_position  # noqa: E402
from geodmp_drake.phase import phase_variable  # noqa: E402
from geodmp_drake.primitives.dmp import ForcingTerm  # noqa: E402
from geodmp_drake.skill import GrindingSkill  # noqa: E402
from geodmp_drake.synthetic import ChamferGeometry, chamfer_demonstration  # noqa: E402
from geodmp_drake.synthetic_motions import chamfer_repeats  # noqa: E402
from geodmp_drake.time_skill import TimeDmpSkill  # noqa: E402

FEED = 0.02
DT = 1e-3
KEYS = ("orientation_max_deg", "orientation_rms_deg", "path_deviation_max_mm", "path_deviation_rms_mm",
        "feed_deviation_max_pct")


def intended():
    return chamfer_demonstration(100.0, position_noise=0.0, orientation_noise_deg=0.0, force_noise=0.0)


def junction_arcs(geo: ChamferGeometry = ChamferGeometry()) -> np.ndarray:
    """Arc length [m] along the tool path (the bevel mid-line) of the two leg / half-circle junctions, and the
    path's whole length."""
    leg = geo.leg_length - geo.path_margin
    half = np.pi * (geo.radius - 0.5 * geo.bevel)
    return np.array([leg, leg + half, 2.0 * leg + half])


def errors(skill, ref: PathReference) -> dict:
    run = skill.execute(FEED, DT)
    e = motion_errors(ref, run.t, run.position, run.quaternion, FEED)
    return {k: float(e[k]) for k in KEYS}


# -- decomposition ---------------------------------------------------------------------------------------------
def decompose(n: int, truth: PathReference, clean, **config) -> dict:
    skill = GrindingSkill(n, **config).fit(clean)
    s, ro = skill.samples, skill.rollout()

    def at_position(p, q):
        return np.rad2deg(orientation_error_at_position(truth, p, q)[0])

    err = at_position(ro.position, ro.quaternion)
    k = int(np.argmax(err))
    tangent = np.gradient(s.position, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    along = np.einsum("ij,ij->i", ro.position - s.position, tangent)
    arc = C.cumulative_arc_length(truth.position)
    idx, _, _ = truth.project(s.position[k:k + 1])
    arc_k = float(C.progress_to_arc_length(arc, idx)[0])
    # the truth's turn rate along the path there [deg/mm]
    j = int(np.clip(np.round(idx[0]), 1, len(truth.position) - 2))
    turn = np.rad2deg(float(quat.distance(truth.quaternion[j + 1:j + 2], truth.quaternion[j - 1:j])[0])) / (
        1e3 * float(arc[j + 1] - arc[j - 1]))
    return {
        "n_basis": n, "smoothing_s": skill.config.smoothing, "synchronize": skill.config.synchronize,
        "floor_max_deg": float(err[k]), "floor_rms_deg": float(np.sqrt(np.mean(err ** 2))),
        "sigma_at_max": float(s.sigma[k]),
        "arc_at_max_mm": 1e3 * arc_k,
        "from_junction_mm": 1e3 * float(np.min(np.abs(arc_k - junction_arcs()[:2]))),
        "samples_vs_truth_at_max_deg": float(at_position(s.position[k:k + 1], s.quaternion[k:k + 1])[0]),
        "samples_vs_truth_max_deg": float(at_position(s.position, s.quaternion).max()),
        "orientation_fit_at_max_deg": float(np.rad2deg(quat.distance(ro.quaternion[k:k + 1], s.quaternion[k:k + 1])[0])),
        "orientation_fit_max_deg": float(np.rad2deg(quat.distance(ro.quaternion, s.quaternion)).max()),
        "position_along_path_at_max_mm": 1e3 * float(along[k]),
        "position_along_path_max_mm": 1e3 * float(np.abs(along).max()),
        "truth_turn_rate_at_max_deg_per_mm": turn,
        "rollout_position_samples_orientation_at_max_deg": float(at_position(ro.position[k:k + 1], s.quaternion[k:k + 1])[0]),
        "samples_position_rollout_orientation_at_max_deg": float(at_position(s.position[k:k + 1], ro.quaternion[k:k + 1])[0]),
    }


# -- levers ----------------------------------------------------------------------------------------------------
def _set_basis(skill: GrindingSkill, make_forcing) -> GrindingSkill:
    """Replace the forcing terms of position and orientation (and the force RBF's basis) of an unfitted skill."""
    n, ax = skill.config.n_basis, skill.config.alpha_x
    skill.position.forcing = make_forcing(n, ax)
    skill.orientation.forcing = make_forcing(n, ax)
    return skill


class WidthForcing(ForcingTerm):
    def __init__(self, n_basis, alpha_x, overlap):
        super().__init__(n_basis, alpha_x, overlap=overlap)


def density_centres(u: np.ndarray, density: np.ndarray, n: int) -> np.ndarray:
    """``n`` centres at equal increments of the cumulative ``density`` on the grid ``u``."""
    c = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(u))])
    return np.interp(np.linspace(0.0, 1.0, n), c / c[-1], u)


class PlacedForcing(ForcingTerm):
    """Centres at equal increments of ``1 + |d target / du|`` (low-passed over one uniform spacing, scaled to mean 1);
    each width ``overlap`` x its local spacing."""

    def fit(self, u, target):
        n, du = self.basis.n_basis, float(u[1] - u[0])
        rate = np.linalg.norm(np.gradient(np.atleast_2d(np.asarray(target).T).T, du, axis=0), axis=1)
        rate = gaussian_filter1d(rate, 1.0 / ((n - 1) * du), mode="nearest")
        centres = density_centres(u, 0.5 + 0.5 * rate / rate.mean(), n)
        self.basis.centers, self.basis.width = centres, self.basis.overlap * np.gradient(centres)
        return super().fit(u, target)


class TrajectoryForcing(ForcingTerm):
    """Weights that minimize the error of the *integrated* trajectory (the forcing residual filtered by the
    semi-implicit Euler transformation system, exact for position, the linear part for orientation) instead of the
    forcing residual itself."""

    def __init__(self, n_basis, alpha_x, alpha_z, beta_z):
        super().__init__(n_basis, alpha_x)
        self.az, self.bz = alpha_z, beta_z

    def fit(self, u, target):
        du = float(u[1] - u[0])
        a = [1.0, -(2.0 - du * self.az - du * du * self.az * self.bz), 1.0 - du * self.az]
        b = [0.0, du * du]
        basis = self.basis(u) * phase_variable(u, self.alpha_x)[:, None]
        hb, ht = lfilter(b, a, basis, axis=0), lfilter(b, a, np.asarray(target, dtype=float), axis=0)
        m = hb.T @ hb
        self.weights = np.linalg.solve(m + 1e-10 * np.trace(m) * np.eye(len(m)), hb.T @ ht)
        return self


class JunctionSkill(GrindingSkill):
    """Centres dense around the chamfer's two leg / half-circle junctions (placed by hand from the known geometry:
    density ``1 + 2 exp(-d^2 / (2 0.02^2))`` in ``sigma``), widths ``overlap`` x local spacing."""

    def fit(self, demo):
        super().fit(demo)
        s = self.samples
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(s.position, axis=0), axis=1))])
        arcs = junction_arcs()
        at = np.interp(arcs[:2] * arc[-1] / arcs[2], arc, s.sigma)
        density = 1.0 + 2.0 * sum(np.exp(-(s.sigma - a) ** 2 / (2 * 0.02 ** 2)) for a in at)
        centres = density_centres(s.sigma, density, self.config.n_basis)
        for prim in (self.position, self.orientation):
            prim.forcing.basis.centers = centres
            prim.forcing.basis.width = prim.forcing.basis.overlap * np.gradient(centres)
        self.position.fit(s.sigma, s.position)
        self.orientation.fit(s.sigma, s.quaternion)
        self._default_rollout = self._phase_map = None
        return self


class PhaseSmoothSkill(GrindingSkill):
    """The phase's speed low-passed in time: ``sigma`` re-drawn so that ``d sigma / dt`` is the pose-path speed
    smoothed with a Gaussian of ``fraction`` of the moving time (pauses bridged), then everything resampled at equal
    steps of that phase."""

    fraction = 0.02

    def _resampled(self, demo, name):
        s = super()._resampled(demo, name)
        dt = np.diff(s.t)
        dt = np.minimum(dt, 3.0 * np.median(dt))
        tau = np.concatenate([[0.0], np.cumsum(dt)])
        grid = np.linspace(0.0, tau[-1], len(s.sigma))
        sig = np.interp(grid, tau, s.sigma)
        speed = gaussian_filter1d(np.gradient(sig, grid), self.fraction * len(grid), mode="nearest")
        phase = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(grid))])
        new_of_old = np.interp(s.sigma, sig, phase / phase[-1])
        old = np.interp(s.sigma, new_of_old, s.sigma)  # old sigma at equal steps of the new phase
        k = np.clip(np.searchsorted(s.sigma, old, side="right") - 1, 0, len(s.sigma) - 2)
        a = (old - s.sigma[k]) / (s.sigma[k + 1] - s.sigma[k])
        return dataclasses.replace(
            s, position=s.position[k] + a[:, None] * (s.position[k + 1] - s.position[k]),
            quaternion=quat.slerp(s.quaternion[k], s.quaternion[k + 1], a),
            force=s.force[k] + a * (s.force[k + 1] - s.force[k]), t=s.t[k] + a * (s.t[k + 1] - s.t[k]))


def levers() -> dict:
    """name -> (factory for a single demonstration, factory for a list), each ``n -> unfitted skill``."""
    def same(f):
        return f, f

    gains = GrindingSkill(2).config
    return {
        "default": same(lambda n: GrindingSkill(n)),
        "without the phase map": same(lambda n: GrindingSkill(n, synchronize=False)),
        "without the kinks": same(lambda n: GrindingSkill(n, kinks=False)),
        "smoothing 25 ms": same(lambda n: GrindingSkill(n, smoothing=0.025)),
        "smoothing 0": same(lambda n: GrindingSkill(n, smoothing=0.0)),
        "length_scale 0.05 m/rad": same(lambda n: GrindingSkill(n, length_scale=0.05)),
        "basis width 0.7 x spacing": same(lambda n: _set_basis(GrindingSkill(n, kinks=False), lambda k, ax: WidthForcing(k, ax, 0.7))),
        "basis width 1.2 x spacing": same(lambda n: _set_basis(GrindingSkill(n, kinks=False), lambda k, ax: WidthForcing(k, ax, 1.2))),
        "centres by the target's rate": same(lambda n: _set_basis(GrindingSkill(n, kinks=False), PlacedForcing)),
        "centres dense at the junctions": same(lambda n: JunctionSkill(n, kinks=False)),
        "forcing fitted in trajectory space": same(lambda n: _set_basis(
            GrindingSkill(n, kinks=False), lambda k, ax: TrajectoryForcing(k, ax, gains.alpha_z, gains.beta_z))),
        "phase speed low-passed (2 %)": same(lambda n: PhaseSmoothSkill(n)),
        "sigma grid 4000": same(lambda n: GrindingSkill(n, n_samples=4000)),
        "list members at 22 ms": (lambda n: GrindingSkill(n), lambda n: GrindingSkill(n, smoothing=0.022)),
    }


def measure(single, several, seeds, basis, truth, clean) -> dict:
    out = {"floor": {}, "chamfer": {}, "repeats": {}}
    for n in basis:
        out["floor"][n] = errors(single(n).fit(clean), truth)
    for n in basis:
        rows = []
        for seed in seeds:
            demo = chamfer_demonstration(100.0, seed=seed)
            sk = single(n).fit(demo)
            rows.append(errors(sk, PathReference(sk.samples.position, sk.samples.quaternion)))
        out["chamfer"][n] = {"orientation_max_mean": float(np.mean([r["orientation_max_deg"] for r in rows])),
                             "orientation_max_worst": float(np.max([r["orientation_max_deg"] for r in rows])),
                             "orientation_rms_mean": float(np.mean([r["orientation_rms_deg"] for r in rows])),
                             "path_max_mean_mm": float(np.mean([r["path_deviation_max_mm"] for r in rows])),
                             "feed_max_worst_pct": float(np.max([r["feed_deviation_max_pct"] for r in rows]))}
    for n in basis:
        one, five = [], []
        for seed in seeds:
            reps = chamfer_repeats(5, seed=seed)
            one.append(np.mean([[errors(single(n).fit(d), truth)[k] for k in KEYS[:4]] for d in reps], axis=0))
            five.append([errors(several(n).fit(reps), truth)[k] for k in KEYS[:4]])
        one, five = np.mean(one, axis=0), np.mean(five, axis=0)
        out["repeats"][n] = {"one": dict(zip(KEYS[:4], one.tolist())), "five": dict(zip(KEYS[:4], five.tolist())),
                             **{f"{k}_ratio": float(f / o) for k, f, o in zip(KEYS[:4], five, one)}}
    return out


def time_arm(seeds, basis) -> dict:
    """The ``time`` arm on the noisy chamfer, measured against the default skill's samples (as in
    bench/orientation_accuracy.py): the level the issue's chamfer targets compare with."""
    out = {}
    for n in basis:
        rows = []
        for seed in seeds:
            demo = chamfer_demonstration(100.0, seed=seed)
            ref = GrindingSkill(n).fit(demo).samples
            rows.append(errors(TimeDmpSkill(n).fit(demo), PathReference(ref.position, ref.quaternion)))
        out[n] = {"orientation_max_mean": float(np.mean([r["orientation_max_deg"] for r in rows])),
                  "orientation_rms_mean": float(np.mean([r["orientation_rms_deg"] for r in rows]))}
    return out


def main(argv=None) -> int:
    args = C.parser(__doc__.split("\n\n")[0]).parse_args(argv)
    C.seed_everything()
    clock = C.Stopwatch()
    out = Path(args.out)
    seeds = (0,) if args.quick else (0, 1, 2, 3, 4)
    basis = (30,) if args.quick else (30, 60)
    clean = intended()
    truth = PathReference(clean.position, clean.quaternion)
    parts = [decompose(n, truth, clean, synchronize=sync) for n in basis for sync in (False, True)]
    parts += [decompose(basis[0], truth, clean, smoothing=0.0, synchronize=sync) for sync in (False, True)]
    chosen = levers()
    if args.quick:
        chosen = {k: chosen[k] for k in ("default", "without the phase map")}
    results = {name: measure(single, several, seeds, basis, truth, clean)
               for name, (single, several) in chosen.items()}
    reference = time_arm(seeds, basis)
    rows = []
    for name, r in results.items():
        for n in basis:
            rows.append({"lever": name, "n_basis": n,
                         "floor_max": r["floor"][n]["orientation_max_deg"],
                         "floor_rms": r["floor"][n]["orientation_rms_deg"],
                         "chamfer_max": r["chamfer"][n]["orientation_max_mean"],
                         "chamfer_worst": r["chamfer"][n]["orientation_max_worst"],
                         "chamfer_rms": r["chamfer"][n]["orientation_rms_mean"],
                         "chamfer_feed": r["chamfer"][n]["feed_max_worst_pct"],
                         "one_max": r["repeats"][n]["one"]["orientation_max_deg"],
                         "five_max": r["repeats"][n]["five"]["orientation_max_deg"],
                         "ratio_max": r["repeats"][n]["orientation_max_deg_ratio"],
                         "ratio_path_max": r["repeats"][n]["path_deviation_max_mm_ratio"],
                         "ratio_rms": r["repeats"][n]["orientation_rms_deg_ratio"]})
    result = {"benchmark": "fit_floor", "quick": args.quick,
              "config": {"seeds": list(seeds), "n_basis": list(basis), "feed_rate_m_s": FEED, "dt_s": DT,
                         "junction_arcs_mm": (1e3 * junction_arcs()[:2]).tolist()},
              "notes": ["floor: the skill fitted to the noise-free intended chamfer, against it (bench/repeats.py's "
                        "demos = 0 row).",
                        "chamfer: bench/orientation_accuracy.py's five seeds at constant feed, each variant against "
                        "its own smoothed, resampled demonstration; time_arm: TimeDmpSkill on the default's yardstick.",
                        "repeats: bench/repeats.py (one = mean of the five single-repeat skills, five = fit of all "
                        "five), against the truth; ratio = five / one.",
                        "decomposition: at the sigma of the floor's largest error on the rollout (no timing)."],
              "decomposition": parts, "levers": results, "time_arm": reference, "table": rows,
              "environment": C.environment(), "runtime_s": clock()}
    C.write_json(out / "fit_floor.json", result)
    print("Fit floor decomposed (the intended chamfer fitted, its largest orientation error at the tool position)")
    print(C.table(parts, [("n_basis", "N", "d"), ("synchronize", "phase map", ""), ("smoothing_s", "smooth s", ".3f"), ("floor_max_deg", "floor", ".3f"),
                          ("from_junction_mm", "from junction mm", ".1f"),
                          ("samples_vs_truth_at_max_deg", "low-pass", ".3f"),
                          ("orientation_fit_at_max_deg", "ori fit", ".3f"),
                          ("position_along_path_at_max_mm", "pos along mm", ".3f"),
                          ("truth_turn_rate_at_max_deg_per_mm", "turn deg/mm", ".3f"),
                          ("rollout_position_samples_orientation_at_max_deg", "pos only", ".3f"),
                          ("samples_position_rollout_orientation_at_max_deg", "ori only", ".3f")]))
    print("\ntime arm on the chamfer (mean max / RMS): "
          + ", ".join(f"N = {n}: {v['orientation_max_mean']:.3f} / {v['orientation_rms_mean']:.3f}"
                      for n, v in reference.items()))
    print(C.table(rows, [("lever", "lever", ""), ("n_basis", "N", "d"), ("floor_max", "floor", ".3f"),
                         ("chamfer_max", "chamfer max", ".3f"), ("chamfer_worst", "worst", ".3f"),
                         ("chamfer_rms", "rms", ".3f"), ("chamfer_feed", "feed %", ".2f"),
                         ("one_max", "1 demo", ".3f"), ("five_max", "5 demos", ".3f"), ("ratio_max", "5/1 max", ".3f"),
                         ("ratio_path_max", "5/1 path", ".3f"), ("ratio_rms", "5/1 rms", ".3f")]))
    print(f"\nwrote {out / 'fit_floor.json'}  ({result['runtime_s']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
