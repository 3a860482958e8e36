# trajswarm scenario (test suite, docs/scenarios.md): Horizontal tool, pointing radially, along a shelf front.
name: horizontal_tool
description: "Horizontal tool, pointing radially, along a shelf front."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.6, 1]
  orientation: [0.677987936461, 0.200829176201, 0.677987936461, -0.200829176201]
  branch: front-up-noflip
vias:
  - name: mid
    position: [1.2, 0, 1.05]
    orientation: [0.707106781187, 0, 0.707106781187, 0]
goal:
  position: [0.9, 0.6, 1]
  orientation: [0.677987936461, -0.200829176201, 0.677987936461, 0.200829176201]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
