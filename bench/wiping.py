"""Fast motions with reversals (a synthetic stand-in for fast kinesthetic recordings): the skill against the time arm
and movement_primitives' CartesianDMP.

    PYTHONPATH=. python bench/wiping.py [--out DIR] [--quick] [--seeds 5,6,7,8,9] [--rate HZ] [--speed LO,HI]

Demonstrations: ``geodmp_drake.synthetic_motions.wiping_demonstration(100 Hz, seed)`` for five seeds (six strokes of
0.2-0.7 m/s peak speed that stop and reverse for an instant, 1.7-2.3 mm between samples, 0.1 mm position noise).
Every arm is replayed on the demonstrator's timing (``demo_timing=True``; CartesianDMP over the demonstration's
duration) at dt = 1 ms and measured against the demonstration as recorded (the raw polyline, as a user would):
the largest and RMS distance of the tool from it, and the orientation error at the tool's position (max and RMS).
The skill's arms are also executed at a constant feed of 20 and 100 mm/s (``execute(feed_rate=v)``): their feed deviation
(max and RMS of ``|tool speed - feed| / feed`` between 10 % and 90 % of the path; the strokes' reversals make every
arm slow down there).

Arms: ``geo`` (GrindingSkill(N), defaults: the time term at the reversals, ``reversal_floor=1.0``), ``time``
(TimeDmpSkill(N), defaults), ``cartesian`` (CartesianDMP, N weights per dimension, on the same smoothed input); and
variants of the skill that show what each choice does: ``geo_no_reversal_term`` (``reversal_floor=0``: the pure
pose-path length, the default before), ``geo_fixed_50ms`` (the 50 ms smoothing whatever the speed,
``smoothing_length=None``), ``geo_no_smoothing`` (``smoothing=0``) and ``geo_speed_floor`` (the time term
everywhere instead, ``speed_floor=0.5, reversal_floor=0``).  ``geo_versus`` counts the seeds on which ``geo`` and
``geo_no_reversal_term`` are at or below ``time`` and ``cartesian`` in path deviation max and orientation max / RMS.

``--seeds``, ``--rate`` and ``--speed`` run cases the default was not chosen on (other seeds, another sample rate,
other stroke speeds); they write ``wiping_<seeds>_<rate>hz_<speed>.json`` instead.

Writes ``wiping.json``.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

from geodmp_drake.metrics import PathReference, feed_deviation, orientation_error_at_position, rms  # noqa: E402
from geodmp_drake.skill import GrindingSkill  # noqa: E402
from geodmp_drake.synthetic_motions import wiping_demonstration  # noqa: E402
from geodmp_drake.time_skill import TimeDmpSkill  # noqa: E402

DT = 1e-3
FEEDS = (0.02, 0.1)  # the constant-feed executions of the skill's arms, m/s (the chamfer's feed, and a fast one)
SEEDS = (0, 1, 2, 3, 4)
RATE, SPEED = 100.0, (0.2, 0.7)
VARIANTS = {"geo": {}, "geo_no_reversal_term": {"reversal_floor": 0.0},
            "geo_fixed_50ms": {"smoothing_length": None}, "geo_no_smoothing": {"smoothing": 0.0},
            "geo_speed_floor": {"speed_floor": 0.5, "reversal_floor": 0.0}}
COUNTED = ("deviation_max_mm", "orientation_max_deg", "orientation_rms_deg")


def measure(ref: PathReference, p, q) -> dict:
    e, _ = orientation_error_at_position(ref, p, q)
    _, _, d = ref.project(p)
    return {"deviation_max_mm": 1e3 * float(d.max()), "deviation_rms_mm": 1e3 * rms(d),
            "orientation_max_deg": float(np.rad2deg(e.max())), "orientation_rms_deg": float(np.rad2deg(rms(e)))}


def evaluate(seed: int, n: int, cartesian: bool, rate: float = RATE, speed=SPEED) -> list[dict]:
    demo = wiping_demonstration(rate, seed=seed, speed_range=speed)
    ref = PathReference(demo.position, demo.quaternion)
    rows = []
    for name, kw in VARIANTS.items():
        sk = GrindingSkill(n, **kw).fit(demo)
        run = sk.execute(dt=DT, demo_timing=True)
        row = {"seed": seed, "n_basis": n, "method": name, "reversals": len(sk.samples.reversals),
               **measure(ref, run.position, run.quaternion)}
        for v in FEEDS:
            fed = sk.execute(feed_rate=v, dt=DT)
            fmax, frms = feed_deviation(fed.t, fed.position, v)
            tag = f"{1e3 * v:g}mm_s"
            row[f"feed_deviation_max_pct_{tag}"], row[f"feed_deviation_rms_pct_{tag}"] = 100.0 * fmax, 100.0 * frms
        rows.append(row)
    ts = TimeDmpSkill(n).fit(demo)
    run = ts.execute(dt=DT, demo_timing=True)
    rows.append({"seed": seed, "n_basis": n, "method": "time", **measure(ref, run.position, run.quaternion)})
    if cartesian:
        sm = ts.smoothed(demo)
        _, p, q = C.cartesian_dmp(sm, n, sm.duration, DT)
        rows.append({"seed": seed, "n_basis": n, "method": "cartesian", **measure(ref, p, q)})
    return rows


def main(argv=None) -> int:
    ap = C.parser(__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default=None, help="comma-separated demonstration seeds (default 0-4)")
    ap.add_argument("--rate", type=float, default=RATE, help="sample rate of the demonstrations [Hz] (default 100)")
    ap.add_argument("--speed", default=None, help="LO,HI peak stroke speeds [m/s] (default 0.2,0.7)")
    args = ap.parse_args(argv)
    C.seed_everything()
    clock = C.Stopwatch()
    out = Path(args.out)
    try:
        seeds = SEEDS if args.seeds is None else tuple(int(v) for v in args.seeds.split(","))
        speed = SPEED if args.speed is None else tuple(float(v) for v in args.speed.split(","))
    except ValueError:
        ap.error(f"--seeds / --speed: expected comma-separated numbers, got {args.seeds!r} / {args.speed!r}")
    if len(speed) != 2:
        ap.error(f"--speed: expected LO,HI, got {args.speed!r}")
    default_case = args.seeds is None and args.rate == RATE and args.speed is None
    seeds = seeds[:2] if args.quick else seeds
    basis = (50,) if args.quick else (15, 30, 50, 100)
    cartesian = C.have_movement_primitives()
    rows = [r for s in seeds for n in basis for r in evaluate(s, n, cartesian, args.rate, speed)]
    methods = list(dict.fromkeys(r["method"] for r in rows))
    summary = []
    for n in basis:
        for m in methods:
            sel = [r for r in rows if r["n_basis"] == n and r["method"] == m]
            s = {"n_basis": n, "method": m, "seeds": len(sel)}
            for k in ("deviation_max_mm", "deviation_rms_mm", "orientation_max_deg", "orientation_rms_deg",
                      *(f"feed_deviation_{stat}_pct_{1e3 * v:g}mm_s" for v in FEEDS for stat in ("max", "rms"))):
                v = [r[k] for r in sel if k in r]
                if not v:
                    continue
                s[f"{k}_mean"], s[f"{k}_worst"] = float(np.mean(v)), float(np.max(v))
            summary.append(s)
    by = {(r["seed"], r["n_basis"], r["method"]): r for r in rows}
    wins = []
    for n in basis:
        for arm in ("geo", "geo_no_reversal_term"):
            for other in ("time", "cartesian"):
                if other in methods:
                    w = {"n_basis": n, "method": arm, "versus": other, "seeds": len(seeds)}
                    for k in COUNTED:
                        w[f"seeds_{k}_le"] = int(sum(by[(s, n, arm)][k] <= by[(s, n, other)][k] for s in seeds))
                    wins.append(w)
    demo = wiping_demonstration(args.rate, seed=seeds[0], speed_range=speed)
    vel = np.linalg.norm(np.diff(demo.position, axis=0), axis=1) / np.diff(demo.t)
    result = {
        "benchmark": "wiping", "quick": args.quick,
        "config": {"seeds": list(seeds), "n_basis": list(basis), "dt_s": DT, "variants": VARIANTS,
                   "rate_hz": args.rate, "speed_range_m_s": list(speed),
                   "demo": f"geodmp_drake.synthetic_motions.wiping_demonstration({args.rate}, seed, "
                           f"speed_range={tuple(speed)})",
                   "demo_first_seed": {"samples": len(demo), "duration_s": demo.duration,
                                  "median_speed_m_s": float(np.median(vel)), "max_speed_m_s": float(vel.max())}},
        "notes": ["Reference: the demonstration as recorded (raw polyline, noise included: its 0.1 mm noise is a floor "
                  "of about 0.2 mm on the maximum deviation).",
                  "Orientation at the tool position is ambiguous at a reversal (both strokes pass the same place with "
                  "the tilt flipping), which dominates every arm's maximum orientation error."],
        "summary": summary, "geo_versus": wins, "rows": rows, "environment": C.environment(), "runtime_s": clock(),
    }
    name = "wiping.json" if default_case else (f"wiping_{'-'.join(map(str, seeds))}_{args.rate:g}hz_"
                                                f"{speed[0]:g}-{speed[1]:g}.json")
    C.write_json(out / name, result)
    print(f"Wiping (reversals), demo timing, {args.rate:g} Hz, {speed[0]:g}-{speed[1]:g} m/s, seeds {list(seeds)}: "
          "mean (worst) over seeds")
    print(C.table(summary, [("n_basis", "N", "d"), ("method", "method", "s"),
                            ("deviation_max_mm_mean", "dev max mm", ".2f"), ("deviation_max_mm_worst", "worst", ".2f"),
                            ("deviation_rms_mm_mean", "dev rms mm", ".3f"),
                            ("orientation_max_deg_mean", "ori max", ".2f"), ("orientation_max_deg_worst", "worst", ".2f"),
                            ("orientation_rms_deg_mean", "ori rms", ".3f"),
                            ("orientation_rms_deg_worst", "worst", ".3f"),
                            ("feed_deviation_rms_pct_20mm_s_mean", "feed rms % 20 mm/s", ".2f"),
                            ("feed_deviation_rms_pct_100mm_s_mean", "100 mm/s", ".2f")]))
    print(C.table(wins, [("n_basis", "N", "d"), ("method", "method", "s"), ("versus", "versus", "s"),
                         ("seeds_deviation_max_mm_le", "#dev max <=", "d"),
                         ("seeds_orientation_max_deg_le", "#ori max <=", "d"),
                         ("seeds_orientation_rms_deg_le", "#ori rms <=", "d"), ("seeds", "of", "d")]))
    print(f"\nwrote {out / name}  ({result['runtime_s']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
