# Joint acceleration limits for the KR15 model (rad/s^2), one per joint, in URDF joint order.
# KUKA publishes no acceleration limits; these are conservative project choices (roughly 0.5 s to
# reach full speed on axes 1-3, 0.4 s on the wrist). Change them here, or point a scenario's
# robot.limits at another file. See docs/robot.md.
acceleration_limits: [5.5, 5.5, 5.5, 14.0, 14.0, 27.0]
