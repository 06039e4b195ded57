"""``geodmp-drake experiment chamfer|surface --out DIR [--quick]``: the experiments' command-line verb."""
from __future__ import annotations

__all__ = ["add_parsers", "run"]

EXPERIMENTS = ("chamfer", "surface")


def add_parsers(subparsers) -> None:
    e = subparsers.add_parser("experiment", help="run a grinding experiment judged by the ground part")
    e.add_argument("name", choices=EXPERIMENTS)
    e.add_argument("--out", required=True)
    e.add_argument("--quick", action="store_true",
                   help="the short test variant (chamfer: geo only, no bundled run; surface: a1 and b1, learned force)")
    e.add_argument("--plan", choices=("flat", "area", "paper"), default="flat",
                   help="surface: the passes over the demonstrated area at spacings whose doses sum flat (default), "
                        "at the paper's spacing, or the paper's a1-a7, b1-b6 25 mm inside it")
    e.add_argument("--jobs", type=int, default=2,
                   help="surface: how many forces (learned, constant) are ground side by side, one process each "
                        "(default 2; 1: one after the other)")
    e.add_argument("--seed", type=int, default=None,
                   help="surface: the demonstrations' seed (default the scenario's demo_seed)")


def run(args) -> int:
    """Run the experiment; 1 if a run did not complete its path (surface: a pass with the learned field; the
    constant force's are reported), everything still written."""
    if args.name == "surface":
        return _surface(args)
    from .chamfer import run_experiment

    m = run_experiment(args.out, quick=args.quick)
    for label, key in (("practiced operator", "practiced_summary"), ("bundled demonstration", "bundled_summary")):
        if key not in m:
            continue
        print(label)
        for name, s in m[key]["stats"].items():
            print(f"  {name:<5} width {s['width_mean_mm']:.3f} mm (spread {s['width_spread_mm']:.3f}), "
                  f"angle max dev {s['angle_max_dev_deg']:.2f} deg (RMS {s['angle_rms_dev_deg']:.2f})")
        for k, v in m[key]["targets"].items():
            print(f"  {k}: {'met' if v else 'NOT met'}")
    print(f"process model width {m['process_model']['nominal_width_mm']:.3f} mm; report -> {args.out}/report.html")
    for run, err in m.get("failed", {}).items():
        print(f"  {run}: FAILED: {err}")
    done = not m.get("failed") and all(r["path_completed"] for d in ("methods", "bundled") for r in m[d].values())
    return 0 if done else 1


def _surface(args) -> int:
    from .surface import run_surface_experiment

    m = run_surface_experiment(args.out, quick=args.quick, plan=args.plan, jobs=args.jobs, seed=args.seed)
    for mode, r in m["modes"].items():
        print(f"{mode:<9} paint removed {r['paint_removed_pct']:.1f} % (left {r['paint_removed_pct_left']:.1f}, right "
              f"{r['paint_removed_pct_right']:.1f}); putty worn {r['putty_worn_pct']:.1f} % (left "
              f"{r['putty_worn_pct_left']:.1f}, right {r['putty_worn_pct_right']:.1f})")
    for k, v in m["targets"].items():
        print(f"  {k}: {'met' if v else 'NOT met'}")
    for mode, r in m["modes"].items():
        short = [p["pass"] for p in r["passes"] if not p["path_completed"]]
        if short:
            print(f"  {mode}: passes that did not complete their path: {', '.join(short)}")
    print(f"report -> {args.out}/report.html")
    # the learned field's passes must complete; the constant force's are the comparison, reported as they ran
    done = all(p["path_completed"] for p in m["modes"]["learned"]["passes"])
    return 0 if done else 1
