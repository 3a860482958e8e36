# trajswarm scenario (test suite, docs/scenarios.md): From tool down to a horizontal tool pointing forward.
name: orient_down_to_horizontal
description: "From tool down to a horizontal tool pointing forward."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.5, 0.5]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: mid
    position: [1.1, -0.1, 0.9]
    orientation: [0, 0.923879532511, 0, -0.382683432365]
goal:
  position: [1.2, 0.2, 1]
  orientation: [0.707106781187, 0, 0.707106781187, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
