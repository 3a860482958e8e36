# trajswarm scenario (test suite, docs/scenarios.md): Through a 0.45 m gap between two pillars.
name: tight_gap
description: "Through a 0.45 m gap between two pillars."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [1, -0.7, 0.4]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: gap
    position: [1.05, 0, 0.45]
    orientation: [0, 1, 0, 0]
goal:
  position: [1, 0.7, 0.4]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles:
  - name: pillar_a
    shape: cylinder
    position: [1.05, -0.34, 0.4]
    radius: 0.1
    length: 0.8
  - name: pillar_b
    shape: cylinder
    position: [1.05, 0.34, 0.4]
    radius: 0.1
    length: 0.8
