# trajswarm scenario (test suite, docs/scenarios.md): Low pick near the floor to a high place, 60 deg turn.
name: low_pick
description: "Low pick near the floor to a high place, 60 deg turn."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [1, -0.4, 0.15]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: rise
    position: [1.1, 0, 0.8]
    orientation: [0, 0.965925826289, 0.258819045103, 0]
goal:
  position: [0.7, 0.6, 1.1]
  orientation: [0, 0.866025403784, 0.5, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles:
  - name: floor
    shape: plane
    position: [0, 0, 0]
    normal: [0, 0, 1]
    allowed_contacts: [base_link]
