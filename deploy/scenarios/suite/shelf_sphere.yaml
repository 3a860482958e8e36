# trajswarm scenario (test suite, docs/scenarios.md): Around a spherical lamp hanging in the way, 2 vias.
name: shelf_sphere
description: "Around a spherical lamp hanging in the way, 2 vias."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.7, 0.5]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: a
    position: [1.25, -0.3, 0.6]
    orientation: [0, 0.991444861374, 0.13052619222, 0]
  - name: b
    position: [1.25, 0.3, 0.6]
    orientation: [0, 0.991444861374, -0.13052619222, 0]
goal:
  position: [0.9, 0.7, 0.5]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles:
  - name: lamp
    shape: sphere
    position: [1.25, 0, 0.75]
    radius: 0.15
