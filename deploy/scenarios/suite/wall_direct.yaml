# trajswarm scenario (test suite, docs/scenarios.md): Direct move along a wall, floor under the base.
name: wall_direct
description: "Direct move along a wall, floor under the base."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.8, -0.6, 0.6]
  orientation: [0, 0.965925826289, -0.258819045103, 0]
  branch: front-up-noflip
vias: []
goal:
  position: [0.8, 0.6, 0.6]
  orientation: [0, 0.965925826289, 0.258819045103, 0]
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
  - name: wall
    shape: plane
    position: [1.3, 0, 0]
    normal: [-1, 0, 0]
