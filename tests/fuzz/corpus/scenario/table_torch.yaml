# trajswarm scenario (test suite, docs/scenarios.md): A torch tool (offset, tilted TCP) over a table; floor and wall.
name: table_torch
description: "A torch tool (offset, tilted TCP) over a table; floor and wall."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
tool:
  name: torch
  tcp: {position: [0.0, 0.08, 0.25], orientation: [0.984807753012, -0.173648177667, -0, -0]}
  spheres:
    - {position: [0, 0.02, 0.08], radius: 0.05}
    - {position: [0, 0.06, 0.18], radius: 0.03}
start:
  position: [0.9, -0.5, 0.5]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: seam
    position: [1.1, 0, 0.5]
    orientation: [0, 1, 0, 0]
goal:
  position: [0.9, 0.5, 0.5]
  orientation: [0, 1, 0, 0]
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
  - name: table
    shape: box
    position: [1.05, 0, 0.3]
    size: [0.6, 1.6, 0.05]
  - name: wall
    shape: plane
    position: [1.75, 0, 0]
    normal: [-1, 0, 0]
