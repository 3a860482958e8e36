# trajswarm scenario (test suite, docs/scenarios.md): Tool tilted 40 deg from the vertical all along.
name: tilted_tool
description: "Tool tilted 40 deg from the vertical all along."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.6, 0.5]
  orientation: [0, 0.939692620786, 0, -0.342020143326]
  branch: front-up-noflip
vias:
  - name: mid
    position: [1.15, 0, 0.75]
    orientation: [0, 0.939692620786, 0, -0.342020143326]
goal:
  position: [0.9, 0.6, 0.5]
  orientation: [0, 0.939692620786, 0, -0.342020143326]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
