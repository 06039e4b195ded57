#!/usr/bin/env python3
"""Chamfer grinding in simulation: learn from the synthetic chamfer demonstration, grind the C-shaped edge.

    python diagrams/chamfer_grinding.py [--scenario diagrams/chamfer.yaml] [--out out/chamfer] [--meshcat]

Writes the report folder: metrics.json, orientation_error.png, force.png, phase.png, path.png and replay.html
(a self-contained meshcat replay; open it in a browser).  ``--meshcat`` also serves the live viewer.
"""
import argparse
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(HERE / "chamfer.yaml"))
    ap.add_argument("--out", default="out/chamfer")
    ap.add_argument("--meshcat", action="store_true", help="open the live meshcat viewer (prints its URL)")
    ap.add_argument("--no-html", action="store_true", help="skip the replay.html recording (faster)")
    args = ap.parse_args(argv)

    from geodmp_drake.report import run_scenario
    from geodmp_drake.scenario import load_scenario

    try:
        scenario = load_scenario(args.scenario)
        metrics = run_scenario(scenario, args.out, meshcat=args.meshcat,
                               record_html=False if args.no_html else None)
    except ValueError as exc:
        print(f"chamfer_grinding: error: {exc}", file=sys.stderr)
        return 2
    rows = [
        ("real-time factor", "real_time_factor", "", 1),
        ("contact on grinding steps", "contact_fraction", "", 100),
        ("normal-force RMS error", "force_rms_error_pct", "% of demonstrated", 1),
        ("first-contact peak / setpoint", "first_contact_peak_ratio", "", 1),
        ("tangential position error (max)", "tangential_error_max_mm", "mm", 1),
        ("orientation tracking error (max)", "orientation_tracking_max_deg", "deg", 1),
        ("orientation vs demonstration (max)", "orientation_vs_demo_max_deg", "deg", 1),
        ("synchronization error (max)", "synchronization_max_deg", "deg", 1),
    ]
    for label, key, unit, scale in rows:
        print(f"{label:<36} {metrics[key] * scale:10.4g} {unit}")
    print(f"report -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
