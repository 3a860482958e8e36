# trajswarm scenario (test suite, docs/scenarios.md): Under a beam 1.15 m high, over a crate.
name: under_beam
description: "Under a beam 1.15 m high, over a crate."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.7, 0.35]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: under
    position: [1.15, 0, 0.75]
    orientation: [0, 1, 0, 0]
goal:
  position: [0.9, 0.7, 0.35]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles:
  - name: beam
    shape: box
    position: [1.2, 0, 1.3]
    size: [0.25, 2, 0.2]
  - name: crate
    shape: box
    position: [1.15, 0, 0.2]
    size: [0.35, 0.35, 0.4]
