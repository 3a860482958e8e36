# Joint acceleration limits for the KR15 model (rad/s^2), one per joint, in URDF joint order.
# KUKA publishes no acceleration limits; these are conservative project choices (roughly 0.5 s to
# reach full speed on axes 1-3, 0.4 s on the wrist). Change them here, or point a scenario's
# robot.limits at another file. See docs/robot.md.
acceleration_limits: [5.5, 5.5, 5.5, 14.0, 14.0, 27.0]
# Joint torque limits (N m), one per joint in URDF joint order: ESTIMATES, not KUKA figures (see
# docs/robot.md, "Torque limits"): the largest |tau| the model needs over 200,000 random poses
# within the joint limits, at rest, every joint at +-its acceleration limit above, with the rated
# 15 kg payload 0.1 m past the flange; times 1.1, rounded up to 10 N m.
torque_limits: [970, 1630, 570, 110, 120, 10]
