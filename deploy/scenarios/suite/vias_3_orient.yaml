# trajswarm scenario (test suite, docs/scenarios.md): Three vias with 30-45 deg orientation changes.
name: vias_3_orient
description: "Three vias with 30-45 deg orientation changes."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.7, 0.45]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: a
    position: [1.15, -0.35, 0.7]
    orientation: [0, 0.984807753012, 0.173648177667, 0]
  - name: b
    position: [1.25, 0, 0.8]
    orientation: [0, 0.965925826289, 0, -0.258819045103]
  - name: c
    position: [1.15, 0.35, 0.7]
    orientation: [0, 0.984807753012, -0.173648177667, 0]
goal:
  position: [0.9, 0.7, 0.45]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 10
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
