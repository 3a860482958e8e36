"""The trajswarm plot tools' shared code (deploy/tools/plot_result.py, plot_comparison.py,
plot_tracking.py; docs/plots.md), one module a concern:
  inputs    the result files (trajectory.csv, history.csv, result.json) and PlotInputError
  summary   a result in a few numbers (comparison table, titles)
  scenario  obstacles, imposed poses and robot files of a scenario
  limits    the joint limits: result.json's, else the robot files'
  urdf      the URDF chain; geometry: rotations, convex hull
  arm       forward kinematics, collision spheres, closest approach
  motion    tool speed, joint jerk, times at the poses
  drawing   matplotlib (Agg): obstacles, poses, the arm, projections, saving
  tool      the end of every tool's main()
Every public name is also here, flat (`import trajswarm_plot as lib; lib.read_result(...)`).
Only the standard library, numpy, matplotlib and PyYAML.
"""

from .inputs import (  # noqa: F401
    TRAJECTORY_FILE, HISTORY_FILE, RESULT_FILE, JOINTS, PlotInputError, read_csv_columns,
    trajectory_columns, read_trajectory, read_history, read_result, check_result_dir, lookup,
    algorithm_name, scenario_name, scenario_path_of)
from .summary import (  # noqa: F401
    format_number, SUMMARY_FIELDS, FLOAT_FIELDS, summarise)
from .geometry import (  # noqa: F401
    unit_quaternion, rotation_matrix, rpy_matrix, axis_angle_matrix, tool_axis, convex_hull)
from .scenario import (  # noqa: F401
    Obstacle, ImposedPose, ScenarioInfo, start_pose_from_trajectory, imposed_poses,
    obstacle_closest_point)
from .limits import (  # noqa: F401
    JointLimits, read_joint_limits, RESULT_LIMITS_KEY, limits_from_result, joint_limits_of)
from .urdf import (  # noqa: F401
    read_chain, origin_of)
from .arm import (  # noqa: F401
    ArmGeometry, joints_at, closest_approach, arm_points)
from .motion import (  # noqa: F401
    path_points, times_at_poses, central_difference, tool_speed, joint_jerk)
from .drawing import (  # noqa: F401
    plt, AXIS_NAMES, OBSTACLE_COLOURS, ALGORITHM_COLOURS, LIMIT_STYLE, obstacle_colour,
    algorithm_colour, draw_obstacles_3d, draw_obstacles_2d, POSE_MARKERS, VIA_MARKER,
    pose_marker, draw_poses_3d, draw_poses_2d, set_equal_aspect_3d, set_view_3d, scene_points,
    use_log_scale, save, sphere_grid, draw_arm_3d, draw_closest_pair_3d, evaluation_ticks,
    mean_cost_label, plot_projections)
from .tool import (  # noqa: F401
    print_outputs)
