# trajswarm scenario (test suite, docs/scenarios.md): Four vias, the tool turning 20 deg at each.
name: vias_4_orient
description: "Four vias, the tool turning 20 deg at each."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.85, -0.75, 0.45]
  orientation: [0, 0.939692620786, -0.342020143326, 0]
  branch: front-up-noflip
vias:
  - name: a
    position: [1.1, -0.45, 0.7]
    orientation: [0, 0.984807753012, -0.173648177667, 0]
  - name: b
    position: [1.25, -0.15, 0.75]
    orientation: [0, 1, 0, 0]
  - name: c
    position: [1.25, 0.15, 0.75]
    orientation: [0, 0.984807753012, 0.173648177667, 0]
  - name: d
    position: [1.1, 0.45, 0.7]
    orientation: [0, 0.939692620786, 0.342020143326, 0]
goal:
  position: [0.85, 0.75, 0.45]
  orientation: [0, 0.866025403784, 0.5, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 13
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
