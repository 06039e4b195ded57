# diagrams/robustness_no_push.yaml with the part measured before the approach: the same 50 draws, and at 0.5 s (before
# the first contact at ~1.5 s) a probe measures the real part with 0.1 mm noise and the path moves onto it (relocalize),
# as a cell measures a part before it grinds it. robustness_relocalized.yaml measures 0.3 s into the grinding instead.
#   geodmp-drake sweep diagrams/robustness_measured.yaml --out out/robustness_measured
# Keys are scenario fields (geodmp_drake/scenario.py); the sweep file's own keys are in geodmp_drake/sweep_spec.py.
base: chamfer.yaml
set:
  workpiece_error: {translation: [0.0, 0.0, 0.0], rotation: !Rpy {deg: [0.0, 0.0, 0.0]}}   # varied below
  push: {duration: 0.0}     # no push, as robustness_no_push.yaml
  relocalize: {at: 0.5, noise: 0.0001, seed: 0}
random:
  samples: 50
  seed: 0
  ranges:
    workpiece_error.translation: [[-0.002, 0.002], [-0.002, 0.002], [-0.002, 0.002]]   # m, each axis within 2 mm
    workpiece_error.rotation.deg: [[0, 0], [0, 0], [-2.0, 2.0]]   # yaw within 2 deg about the half circle's centre
    force_scale: [0.7, 1.3]
    feed_rate: [0.010, 0.040]                       # m/s
    push.start: [3.0, 8.0]                          # s (grinding starts at 1.7 s)
success:                                            # the chamfer's targets (README)
  contact_fraction: {min: 0.99}
  force_rms_error_pct: {max: 5.0}
  path_completed: true
plot: [force_rms_error_pct, contact_fraction, tangential_error_max_mm, tracking_error_max_mm]
