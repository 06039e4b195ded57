# Free-form surface grinding (paper section IV.B): the iiwa14 grinds the free-form panel with the compliant disc
# along a path between two surface points.  The raster demonstrations over the panel (thicker coating on the left
# half: 20 N there, 12 N on the right) are encoded as a surface (height, orientation and force fields); the path
# from `start` to `goal` generated on it is what the skill learns.  Every key is documented in
# geodmp_drake/scenario.py; anything not listed keeps its default.
demonstration: synthetic_surface
demo_rate: 100.0
surface_model: {grid: [16, 12], width: 1.5, radius: 0.02, passes: 10}
surface_path:               # world (robot base) frame [m]: left-front to right-back, across both force halves
  start: [0.49, -0.04]
  goal: [0.61, 0.04]
n_basis: 30
tool: disc
workpiece: panel
workpiece_position: [0.55, 0.0, -0.10]
feed_rate: 0.02             # m/s along the path
max_angular_rate: 1.0       # rad/s
max_acceleration: 0.1       # m/s^2
stop_distance: 0.0004       # m of tracking error at which the phase stops
force_scale: 1.0
control_period: 0.004       # s, controller and phase (a multiple of the 1 ms plant step)
# Gains of the disc on the curved panel (each measured on this path with pydrake 1.51.1):
# * contact_stiffness 5e4 N/m: the flat disc on the curved panel touches only part of its face (its centre on the
#   convex parts, its rim over the concave ones), so dF/dd along this path is 1.8e4-9.4e4 N/m at 12-20 N, not the
#   flat-on-flat 2e5 of the disc's tuning note.  With 2e5 the force lagged the approach ramp by ~6 N, the integral
#   wound up and the first contact peaked at 1.30x the set point; with 5e4: 1.08x.
# * translational_stiffness 8000 N/m: entering a concave area the disc's leading rim digs in and plows (up to
#   ~1 N beyond friction).  At 2000 N/m the 0.4 mm stop distance left 0.8 N of spring to overcome it: the tool
#   stalled at x = 0.556 m (phase stopping held the command, path not completed).  5000 N/m completes this path
#   but not coverage pass b4 (diagrams/surface_coverage.py: it crawls at 2 % of the feed in the dip, stopped at
#   sigma 0.84); 8000 N/m completes all 13 passes.
# * rotational_stiffness 400 N m/rad: the rim contact's moments tilted the disc 0.19 deg from its command at
#   150 N m/rad, which is 0.33 mm of the phase's pose error (length_scale 0.1 m/rad) and held the feed to a third.
gains:
  contact_stiffness: 5.0e4
  translational_stiffness: 8000.0
  rotational_stiffness: 400.0
approach:
  close_time: 1.0
  preload_depth: 0.0
visualization:
  meshcat: false
  record_html: true
plant_config:
  time_step: 0.001
  contact_model: hydroelastic_with_fallback
  discrete_contact_approximation: lagged
  use_sampled_output_ports: false   # the plant step is a discrete update: see station.default_plant_config
