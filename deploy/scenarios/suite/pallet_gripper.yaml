# trajswarm scenario (test suite, docs/scenarios.md): Gripper TCP 3 cm above a pallet (the flange alone would be 0.21 m above).
name: pallet_gripper
description: "Gripper TCP 3 cm above a pallet (the flange alone would be 0.21 m above)."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
tool:
  name: gripper
  tcp: {position: [0, 0, 0.18], orientation: [1, 0, 0, 0]}
  spheres:
    - {position: [0, 0, 0.06], radius: 0.06}
    - {position: [0, 0, 0.14], radius: 0.035}
start:
  position: [1, -0.5, 0.43]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: up
    position: [1.05, 0, 0.8]
    orientation: [0, 1, 0, 0]
goal:
  position: [1, 0.5, 0.43]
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
  - name: pallet_a
    shape: box
    position: [1, -0.5, 0.2]
    size: [0.6, 0.4, 0.4]
  - name: pallet_b
    shape: box
    position: [1, 0.5, 0.2]
    size: [0.6, 0.4, 0.4]
