# KUKA axis convention of the KR15 model (kr15.urdf beside this file), read by
# `trajswarm robot fk/ik --kuka`, `robot info` and `trajswarm export --format krl`.
#
#   URDF joint angle (rad) = sign * KUKA axis (deg) * pi/180 + offset_deg * pi/180
#
# Derived from the DH table the URDF encodes, against KUKA's axis directions as ROS-Industrial's
# KUKA descriptions give them (A1 about -z, A2 and A3 about +y, A4 about -x, A5 about +y, A6 about
# -x, all in the stretched pose A = 0, arm along +x). At KUKA's HOME {A1 0, A2 -90, A3 90, A4 0,
# A5 0, A6 0} the model's joint axes 4, 5, 6 point along +x, +y, -x, hence the signs of 4-6 below;
# the model's joints 1-6 = (0, -90, 0, 0, 0, 0) deg there. The URDF's tool0 differs from KUKA's
# FLANGE frame by a half turn about the flange axis (tool0 x points up at HOME, FLANGE x down);
# axis values are not affected. See docs/robot.md, "KUKA axes A1-A6".
robot: kuka_kr15
axes:
  - {axis: A1, joint: joint_1, sign: -1, offset_deg: 0}
  - {axis: A2, joint: joint_2, sign: 1, offset_deg: 0}
  - {axis: A3, joint: joint_3, sign: 1, offset_deg: -90}
  - {axis: A4, joint: joint_4, sign: -1, offset_deg: 0}
  - {axis: A5, joint: joint_5, sign: 1, offset_deg: 0}
  - {axis: A6, joint: joint_6, sign: 1, offset_deg: 0}
