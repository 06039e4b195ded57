# The coating experiment (paper section IV.B; geodmp_drake/experiments/surface.py): the disc grinds the paint
# (2 mm left, 1 mm right) over 2.5 mm of putty on the free-form panel in the fine passes a1-a7, b1-b6, the removal
# carried from pass to pass.  Everything as diagrams/surface.yaml (see the reasons there), plus the removal; the
# coating's thicknesses and k_p are the documented defaults of geodmp_drake/scenario.py (Removal).
demonstration: synthetic_surface
demo_rate: 100.0
# The operator's raster runs 20 mm past the panel's edges (the disc overhanging, held flat on the panel, the force
# eased to keep the pressure: geodmp_drake/synthetic_overhang.py), as a painter sanding a panel up to its edges does.
surface_model: {grid: [16, 12], width: 1.5, radius: 0.02, passes: 10, edge_margin: [-0.02, -0.02],
                keep_pressure: true}
surface_path: {start: [0.49, -0.04], goal: [0.61, 0.04]}   # replaced by each pass's start and goal
n_basis: 30
tool: disc
workpiece: panel
workpiece_position: [0.55, 0.0, -0.10]
# The arm's posture seed: the panel's nominal posture (geodmp_drake/station.py, Q_NOMINAL_PANEL) with joint 3 turned
# -0.6 rad. With the nominal one, the raster past the edges takes pass a10 of demonstration seeds 1 and 2 close to a
# wrist singularity (joint 5 steps 0.25-0.33 rad between IK samples 6 mm apart); with this one the largest step over
# seeds 0-2 and every pass is 0.10 rad.
q_nominal: [0.3393, 1.4707, -1.2611, -1.2446, -2.1845, -1.1257, -0.6010]
feed_rate: 0.02
gains:
  contact_stiffness: 5.0e4
  translational_stiffness: 8000.0
  rotational_stiffness: 400.0
approach:
  close_time: 1.0
  preload_depth: 0.0
removal:
  enabled: true
  spindle_speed: 10000.0    # rev/min: a pneumatic disc sander's free speed (10000-12000 rev/min is typical)
  resolution: 0.002         # m: map cells (the disc's patch is its 30 mm radius)
  follow: false             # the contact runs on the bare panel; the pressure follows the coating (coating_contact)
  period: 0.02              # s: the disc moves 0.4 mm per removal step, a fifth of a map cell
visualization:
  record_html: false
