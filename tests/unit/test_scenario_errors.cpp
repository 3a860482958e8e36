// Scenario loader errors: one test per kind of error, each asserting that the message names the
// scenario, the field or the pose; and the `algorithm:` field.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scenario_test_support.hpp"
#include "test_support.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/problem/scenario.hpp"

namespace {

using Eigen::Vector3d;
using trajswarm::Error;
using trajswarm::Scenario;
using trajswarm::ScenarioSources;
using namespace trajswarm::test;

// ---------------------------------------------------------------------------------------------
// Loader errors: one test per kind; each message names the scenario, the field or the pose.

TEST(ScenarioErrors, UnknownKeyIsNamedWithWhereItIsAndTheKnownKeys) {
    expect_error(
        edited("free", "  samples: 64", "  sample: 64"),
        {"scenario '", "free.yaml", "unknown key 'sample' in path", "did you mean 'samples'?",
         "known keys: degree, free_control_points, samples", "(line "});
    expect_error(edited("free", "name: free\n", "name: free\ncolour: red\n"),
                 {"unknown key 'colour' at the top level", "known keys: name, description"});
    expect_error(
        edited("one_obstacle", "    radius: 0.10\n", "    radius: 0.10\n    size: [1, 1, 1]\n"),
        {"unknown key 'size' in obstacles[0] (a cylinder)", "radius, length"});
    expect_error(
        edited("free", "  branch: front-up-noflip\n", "  branch: front-up-noflip\n  name: g\n"),
        {"unknown key 'name' in goal"});
}

TEST(ScenarioErrors, MissingFieldIsNamed) {
    expect_error(edited("free", "goal:\n  position: [0.9, 0.7, 0.4]\n", "goal:\n"),
                 {"goal.position: missing required field"});
    expect_error(edited("free", "  free_control_points: 8", "  #"),
                 {"path.free_control_points: missing required field"});
    expect_error(edited("one_obstacle", "    length: 0.65\n", ""),
                 {"obstacles[0].length: missing required field"});
    expect_error(edited("free", "  - name: transfer\n", "  - \n"), {"vias[0].name: missing"});
    ScenarioSources no_name = shipped_sources("free");
    no_name.yaml = edit(no_name.yaml, "name: free\n", "");
    expect_error(no_name, {"name: missing required field"});
}

TEST(ScenarioErrors, NaNIsRejectedInEveryForm) {
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[0.9, 0.7, .nan]"),
                 {"goal.position[2]: NaN or infinity is not allowed", "'.nan'"});
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[0.9, nan, 0.4]"),
                 {"goal.position[1]: NaN or infinity is not allowed", "'nan'"});
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[\"NaN\", 0.7, 0.4]"),
                 {"goal.position[0]: expected a number, got the quoted text 'NaN'"});
    expect_error(edited("free", "  execution_time: 1.0", "  execution_time: .NaN"),
                 {"weights.execution_time: NaN"});
    expect_error(edited("free", "[-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
                        "[-0.66, -0.65, 0.35, 0.0, -nan, 0.66]"),
                 {"start.joints[4]: NaN"});
}

TEST(ScenarioErrors, InfinityIsRejectedInEveryForm) {
    expect_error(edited("free", "[1.2, 0.0, 0.7]", "[.inf, 0.0, 0.7]"),
                 {"vias[0].position[0]: NaN or infinity is not allowed"});
    expect_error(edited("one_obstacle", "    radius: 0.10", "    radius: -.inf"),
                 {"obstacles[0].radius: NaN or infinity"});
    expect_error(edited("one_obstacle", "    radius: 0.10", "    radius: inf"),
                 {"obstacles[0].radius: NaN or infinity"});
    expect_error(edited("free", "  clearance_margin: 0.05", "  clearance_margin: 1e400"),
                 {"penalties.clearance_margin: number '1e400' is out of range"});
    expect_error(edited("free", "max: [1.5, 1.0, 1.3]", "max: [1.5, +Infinity, 1.3]"),
                 {"path.workspace.max[1]: NaN or infinity"});
}

TEST(ScenarioErrors, ZeroNormQuaternionIsNamed) {
    expect_error(edited("free", "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0, 0.0]",
                        "  position: [0.9, 0.7, 0.4]\n  orientation: [0, 0, 0, 0]"),
                 {"free.yaml': goal.orientation: zero-norm quaternion"});
    expect_error(edited("two_obstacles", "[0.9887710779360422, 0.0, 0.0, 0.14943813247359922]",
                        "[0, 0, 0, 1e-12]"),
                 {"obstacles[1].orientation: zero-norm quaternion"});
}

TEST(ScenarioErrors, UnnormalisedQuaternionIsNormalised) {
    const Scenario s = trajswarm::build_scenario(
        edited("free", "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0, 0.0]",
               "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 3.0, 0.0, 0.0]"));
    EXPECT_NEAR(s.imposed[2].pose.orientation.norm(), 1.0, 1e-15);
    EXPECT_NEAR(s.path.imposed[2].orientation.norm(), 1.0, 1e-15);
    EXPECT_EQ(s.imposed[2].pose.orientation.x(), 1.0);
}

TEST(ScenarioErrors, UnreachableImposedPoseIsNamed) {
    // 2.5 m from the base axis: beyond the arm's ~1.9 m reach on every branch.
    expect_error(edited("free", "[1.2, 0.0, 0.7]", "[2.5, 0.0, 0.7]"),
                 {"via 'transfer' is unreachable on branch front-up-noflip within the joint "
                  "limits",
                  "no branch reaches it"});
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[0.0, 0.0, 3.0]"),
                 {"the goal is unreachable on branch front-up-noflip"});
    // Close to the base axis the front shoulder cannot fold back enough; the back shoulder can.
    expect_error(edited("free", "[0.9, 0.7, 0.4]", "[0.3, 0.0, 0.5]"),
                 {"the goal is unreachable on branch front-up-noflip within the joint limits "
                  "(reachable on: back-up-noflip, back-up-flip)"});
    // A start pose out of reach.
    ScenarioSources start_pose = shipped_sources("free");
    start_pose.yaml = edit(
        start_pose.yaml, "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]\n",
        "  position: [3.0, 0.0, 0.5]\n  orientation: [1, 0, 0, 0]\n  branch: front-up-noflip\n");
    expect_error(start_pose, {"the start pose is unreachable on branch front-up-noflip"});
}

TEST(ScenarioErrors, BranchMismatchAlongThePathIsNamed) {
    expect_error(edited("free", "  branch: front-up-noflip", "  branch: front-up-flip"),
                 {"goal.branch: 'front-up-flip' differs from the start configuration's branch "
                  "'front-up-noflip'"});
    expect_error(
        edited("free", "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]\n",
               "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]\n  branch: back-up-noflip\n"),
        {"start.branch: 'back-up-noflip' is not the branch of start.joints "
         "('front-up-noflip')"});
}

TEST(ScenarioErrors, ObstacleIntersectingTheRobotAtTheStartIsNamed) {
    // A 2 cm ball 5 cm below the tool point (the tool points down): inside the tool sphere
    // (r 0.062) but clear of the flange sphere above it (0.12 - 0.095 - 0.02 > 0).
    const Scenario free = trajswarm::load_scenario(scenario_path("free"));
    const Vector3d p = free.imposed[0].pose.position - Vector3d(0, 0, 0.05);
    const std::string ball = "obstacles:\n  - name: blocker\n    shape: sphere\n    position: [" +
                             format(p.x()) + ", " + format(p.y()) + ", " + format(p.z()) +
                             "]\n    radius: 0.02\n";
    expect_error(edited("free", "obstacles: []\n", ball),
                 {"obstacle 'blocker' intersects the robot's link 'tool0' at the start "
                  "configuration",
                  "penetration 0.032 m"});
    // Around the base: the base link's sphere.
    expect_error(
        edited("free", "obstacles: []\n",
               "obstacles:\n  - {name: plinth, shape: box, position: [0.3, 0, 0.1], size: [0.2, "
               "0.2, 0.2]}\n"),
        {"obstacle 'plinth' intersects the robot's link 'base_link' at the start configuration"});
}

TEST(ScenarioErrors, ObstacleIntersectingTheRobotAtAViaIsNamed) {
    const Vector3d p = kViaPosition - Vector3d(0, 0, 0.05);
    const std::string ball = "obstacles:\n  - name: blocker\n    shape: sphere\n    position: [" +
                             format(p.x()) + ", " + format(p.y()) + ", " + format(p.z()) +
                             "]\n    radius: 0.02\n";
    expect_error(edited("free", "obstacles: []\n", ball),
                 {"obstacle 'blocker' intersects the robot's link 'tool0' at the via 'transfer' "
                  "configuration"});
}

TEST(ScenarioErrors, WrongVectorLengthIsNamed) {
    expect_error(edited("free", "[1.2, 0.0, 0.7]", "[1.2, 0.0]"),
                 {"vias[0].position: expected a list of 3 numbers (x, y, z in metres), got 2 "
                  "value(s)"});
    expect_error(edited("free", "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0, 0.0]",
                        "  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0]"),
                 {"goal.orientation: expected a list of 4 numbers (w, x, y, z), got 3"});
    expect_error(
        edited("free", "[-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]", "[-0.66, -0.65, 0.35, 0.0, 0.30]"),
        {"start.joints: expected a list of 6 numbers (radians), got 5"});
    expect_error(edited("two_obstacles", "size: [0.25, 0.25, 0.65]", "size: 0.25"),
                 {"obstacles[1].size: expected a list of 3 numbers", "got no list"});
}

TEST(ScenarioErrors, UnknownShapeIsNamed) {
    expect_error(edited("one_obstacle", "shape: cylinder", "shape: cone"),
                 {"obstacles[0].shape: unknown obstacle shape 'cone' (known: sphere, box, "
                  "cylinder, plane)"});
}

TEST(ScenarioErrors, UnknownBranchIsNamed) {
    expect_error(edited("free", "  branch: front-up-noflip", "  branch: front-sideways"),
                 {"goal.branch: unknown IK branch 'front-sideways'"});
}

TEST(ScenarioErrors, BadUrdfReportsTheRobotModelsMessage) {
    ScenarioSources broken = shipped_sources("free");
    broken.urdf_xml = "<robot name='r'><link name='base_link'></robot>";
    expect_error(broken, {"free.yaml': robot.urdf: URDF: malformed document"});

    expect_error(edited("free", "  tip_link: tool0", "  tip_link: flange"),
                 {"robot.urdf: URDF: tip link 'flange' not found"});

    ScenarioSources empty = shipped_sources("free");
    empty.urdf_xml.clear();
    expect_error(empty, {"robot.urdf: the sources carry no URDF content"});

    ScenarioSources five = shipped_sources("free");
    five.acceleration_limits = {1, 2, 3, 4, 5};
    expect_error(five, {"robot.limits: acceleration limits: expected 6 values, got 5"});
}

TEST(ScenarioErrors, OtherValueChecksNameTheirField) {
    struct Case {
        std::string file, from, to;
        std::vector<std::string> parts;
    };
    const std::vector<Case> cases = {
        {"free",
         "  samples: 64",
         "  samples: 1",
         {"path.samples: 1 is out of range (allowed 2..100000)"}},
        {"free", "  samples: 64", "  samples: 100001", {"path.samples: 100001 is out of range"}},
        {"free", "  samples: 64", "  samples: 64.5", {"path.samples: expected a whole number"}},
        {"free", "  degree: 3", "  degree: 8", {"path.degree: 8 is out of range (allowed 2..7)"}},
        {"free", "  degree: 3", "  degree: 1", {"path.degree: 1 is out of range"}},
        {"free",
         "  free_control_points: 8",
         "  free_control_points: 1",
         {"path: path with 1 via pose(s) and degree 3 needs at least 2 free control points, got "
          "1"}},
        {"free",
         "min: [0.4, -1.0, 0.1]",
         "min: [0.4, -1.0, 1.4]",
         {"path.workspace: min exceeds max on z (1.4 > 1.3)"}},
        {"free",
         "weight_range: [0.5, 2.0]",
         "weight_range: [2.0, 0.5]",
         {"path.weight_range: need 0 < min <= max"}},
        {"two_obstacles",
         "size: [0.25, 0.25, 0.65]",
         "size: [0.25, -0.25, 0.65]",
         {"obstacles[1].size[1]: must be positive, got -0.25"}},
        {"one_obstacle", "radius: 0.10", "radius: 0", {"obstacles[0].radius: must be positive"}},
        {"two_obstacles",
         "  - name: crate",
         "  - name: pillar",
         {"obstacles[1].name: duplicate obstacle name 'pillar'"}},
        {"free",
         "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
         "  joints: [-0.66, -0.65, 1.5, 0.0, 0.30, 0.66]",
         {"start.joints[2]: 1.5 rad is outside the limits [-3.83972, 1.11701] of joint "
          "'joint_3'"}},
        {"free",
         "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
         "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]\n  position: [1, 0, 1]",
         {"start: give either joints or position/orientation, not both"}},
        {"free",
         "  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]",
         "  position: [0.9, -0.7, 0.4]\n  orientation: [0, 1, 0, 0]",
         {"start.branch: missing required field"}},
        {"free",
         "  execution_time: 1.0",
         "  execution_time: -1.0",
         {"weights.execution_time: must not be negative, got -1"}},
        {"free",
         "  collision: 100.0",
         "  collision: \"100\"",
         {"penalties.collision: expected a number, got the quoted text '100'"}},
        {"free",
         "  collision: 100.0",
         "  collision: lots",
         {"penalties.collision: expected a number, got 'lots'"}},
        {"free",
         "  collision: 100.0",
         "  collision: [1]",
         {"penalties.collision: expected a number"}},
        {"free",
         "  collision: 100.0",
         "  collision: 100.0\n  collision: 50.0",
         {"penalties: duplicate key 'collision'"}},
        {"free",
         "vias:\n  - name: transfer\n    position: [1.2, 0.0, 0.7]\n    orientation: [0.0, 1.0, "
         "0.0, 0.0]\n",
         "vias: {transfer: 1}\n",
         {"vias: expected a list of via poses (or [] for a direct move)"}},
        {"free", "  - name: transfer\n", "  - name: goal\n", {"vias[0].name: 'goal' is reserved"}},
        {"free", "obstacles: []", "obstacles: {pillar: 1}", {"obstacles: expected a list"}},
        {"free",
         "goal:\n  position: [0.9, 0.7, 0.4]\n  orientation: [0.0, 1.0, 0.0, 0.0]\n  branch: "
         "front-up-noflip\n",
         "goal: [1, 2]\n",
         {"goal: expected a mapping"}},
        {"free", "path:\n  degree", "path:\n  [degree", {"YAML syntax error"}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.to);
        expect_error(edited(c.file, c.from, c.to), c.parts);
    }

    // Two vias with one name.
    ScenarioSources twice = shipped_sources("free");
    const std::string via =
        "  - name: transfer\n    position: [1.2, 0.0, 0.7]\n    orientation: [0.0, 1.0, 0.0, "
        "0.0]\n";
    twice.yaml = edit(twice.yaml, via, via + via);
    expect_error(twice, {"vias[1].name: duplicate via name 'transfer'"});
}

// `algorithm:` is kept as written (the planner checks the engine name: test_planner.cpp).
TEST(ScenarioAlgorithm, IsReadAsWrittenAndMustBeANonEmptyText) {
    EXPECT_EQ(trajswarm::build_scenario(shipped_sources("free")).algorithm, "");
    const Scenario named =
        trajswarm::build_scenario(edited("free", "name: free\n", "name: free\nalgorithm: cmaes\n"));
    EXPECT_EQ(named.algorithm, "cmaes");
    expect_error(edited("free", "name: free\n", "name: free\nalgorithm: \"\"\n"),
                 {"algorithm: must not be empty"});
    expect_error(edited("free", "name: free\n", "name: free\nalgorithm: [pso]\n"),
                 {"algorithm: expected a text value"});
}

TEST(ScenarioErrors, ReadingReportsMissingFiles) {
    try {
        trajswarm::read_scenario_sources(scenario_path("no_such_scenario"));
        ADD_FAILURE() << "no error for a missing file";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no_such_scenario.yaml': cannot open the file"),
                  std::string::npos)
            << e.what();
    }
    // A copy whose robot file path points nowhere.
    const std::string path = "/tmp/trajswarm_test_scenario_" + std::to_string(getpid()) + ".yaml";
    {
        std::ofstream out(path);
        out << edit(read_file(scenario_path("free")), "../robots/kr15/kr15.urdf", "missing.urdf");
    }
    try {
        trajswarm::read_scenario_sources(path);
        ADD_FAILURE() << "no error for a missing URDF";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("robot.urdf: cannot open '/tmp/missing.urdf'"),
                  std::string::npos)
            << e.what();
    }
    std::remove(path.c_str());
}

}  // namespace
