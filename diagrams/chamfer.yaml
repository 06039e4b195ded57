# Chamfer grinding (paper section IV.A): the iiwa14 grinds the 45 deg bevel of the C-shaped workpiece with the
# pen, driven by a skill learned from the synthetic chamfer demonstration. Every key is documented in
# geodmp_drake/scenario.py; anything not listed keeps its default.
demonstration: synthetic_chamfer
demo_rate: 100.0
n_basis: 30
tool: pen
workpiece: chamfer
workpiece_position: [0.50, 0.0, -0.10]
feed_rate: 0.02             # m/s along the edge
max_angular_rate: 1.0       # rad/s
max_acceleration: 0.1       # m/s^2
stop_distance: 0.0004       # m of tracking error at which the phase stops
force_scale: 1.0
control_period: 0.004       # s, controller and phase (a multiple of the 1 ms plant step)
visualization:
  meshcat: false
  record_html: true
plant_config:
  time_step: 0.001
  contact_model: hydroelastic_with_fallback
  discrete_contact_approximation: lagged
  use_sampled_output_ports: false   # the plant step is a discrete update: see station.default_plant_config
