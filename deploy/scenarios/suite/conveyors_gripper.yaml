# trajswarm scenario (test suite, docs/scenarios.md): Pick-and-place between two conveyors with a gripper (TCP 0.18 m), floor under the base.
name: conveyors_gripper
description: "Pick-and-place between two conveyors with a gripper (TCP 0.18 m), floor under the base."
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
  position: [0.2, -1, 0.55]
  orientation: [0, 0.707106781187, -0.707106781187, 0]
  branch: front-up-noflip
vias:
  - name: lift
    position: [0.8, -0.4, 0.85]
    orientation: [0, 0.923879532511, -0.382683432365, 0]
goal:
  position: [0.8, 0.6, 0.55]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [-0.2, -1.3, 0.05], max: [1.5, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles:
  - name: floor
    shape: plane
    position: [0, 0, 0]
    normal: [0, 0, 1]
    allowed_contacts: [base_link]
  - name: conveyor_in
    shape: box
    position: [0.2, -1, 0.2]
    size: [0.5, 0.5, 0.4]
  - name: conveyor_out
    shape: box
    position: [0.8, 0.75, 0.2]
    size: [0.5, 0.5, 0.4]
