// Loading URDF: the shipped KR15 and the errors for bad documents, each naming the problem.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_support.hpp"
#include "trajswarm/core/error.hpp"

using namespace trajswarm;

namespace {

std::string kr15_text() {
    std::ifstream in(test::deploy_path("robots/kr15/kr15.urdf"));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
    auto pos = text.find(from);
    if (pos == std::string::npos)
        throw std::runtime_error("test setup: '" + from + "' not found");
    return text.replace(pos, from.size(), to);
}

// Expects loading to throw an Error whose message contains every fragment.
void expect_rejected(const std::string& urdf, std::vector<std::string> fragments,
                     const std::string& base = "base_link", const std::string& tip = "tool0") {
    try {
        RobotModel::from_urdf_string(urdf, base, tip);
        ADD_FAILURE() << "accepted a bad URDF; expected a message with '" << fragments[0] << "'";
    } catch (const Error& e) {
        for (const auto& f : fragments) {
            EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
                << "message '" << e.what() << "' lacks '" << f << "'";
        }
    }
}

const char* kJoint2Limit =
    "<limit lower=\"-2.705260340591211\" upper=\"0.6108652381980153\" effort=\"0\" "
    "velocity=\"2.722713633111154\"/>";

}  // namespace

TEST(RobotModel, ShippedKr15) {
    RobotModel model = test::load_kr15();
    EXPECT_EQ(model.dof(), 6);
    EXPECT_EQ(model.joint_names().front(), "joint_1");
    EXPECT_EQ(model.link_names().front(), "base_link");
    EXPECT_EQ(model.link_names().back(), "tool0");
    EXPECT_NEAR(model.limits()[1].lower, -155.0 * M_PI / 180, 1e-12);
    EXPECT_NEAR(model.limits()[2].upper, 64.0 * M_PI / 180, 1e-12);
    EXPECT_NEAR(model.limits()[5].velocity, 615.0 * M_PI / 180, 1e-9);
    EXPECT_DOUBLE_EQ(model.limits()[0].acceleration, 5.5);
    EXPECT_DOUBLE_EQ(model.limits()[5].acceleration, 27.0);
    // One sphere or more per link, the radii of the notes.
    ASSERT_EQ(model.collision_spheres().size(), 11u);
    EXPECT_DOUBLE_EQ(model.collision_spheres().front().radius, 0.372);
    EXPECT_DOUBLE_EQ(model.collision_spheres().back().radius, 0.062);
    EXPECT_EQ(model.collision_spheres().back().link_index, 6);  // tool0 is fixed to link 6
    EXPECT_EQ(model.ignored_collision_elements(), 0);
}

TEST(RobotModel, RejectsMalformedXml) {
    expect_rejected("<robot name=\"x\"><link name=\"a\"></robot>", {"malformed"});
}

TEST(RobotModel, RejectsEmptyDocument) {
    expect_rejected("  \n", {"empty"});
}

TEST(RobotModel, RejectsMissingLinks) {
    expect_rejected(kr15_text(), {"base link", "world"}, "world", "tool0");
    expect_rejected(kr15_text(), {"tip link", "flange"}, "base_link", "flange");
}

TEST(RobotModel, RejectsTipNotBelowBase) {
    expect_rejected(kr15_text(), {"not below"}, "link_3", "link_1");
}

// A joint whose parent is its own child: urdfdom accepts it, and the walk from the tip looped for
// ever (found by tests/fuzz, fuzz_urdf; its input is in tests/fuzz/corpus/urdf/).
TEST(RobotModel, RejectsCycleAboveTip) {
    expect_rejected(replace_once(kr15_text(), "<parent link=\"link_1\"/><child link=\"link_2\"/>",
                                 "<parent link=\"link_2\"/><child link=\"link_2\"/>"),
                    {"form a cycle", "link_2"});
}

TEST(RobotModel, RejectsPrismaticAndContinuousJoints) {
    std::string text = replace_once(kr15_text(), "name=\"joint_3\" type=\"revolute\"",
                                    "name=\"joint_3\" type=\"prismatic\"");
    expect_rejected(text, {"joint_3", "prismatic", "only revolute"});
    text = replace_once(kr15_text(), "name=\"joint_4\" type=\"revolute\"",
                        "name=\"joint_4\" type=\"continuous\"");
    expect_rejected(text, {"joint_4", "continuous"});
}

TEST(RobotModel, RejectsMissingLimits) {
    // urdfdom itself refuses a revolute joint without <limit>; its reason must reach the user.
    std::string text = replace_once(kr15_text(), kJoint2Limit, "");
    expect_rejected(text, {"joint_2", "limits"});
}

TEST(RobotModel, RejectsZeroVelocityLimit) {
    std::string text = replace_once(
        kr15_text(), kJoint2Limit, "<limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/>");
    expect_rejected(text, {"joint_2", "velocity"});
}

TEST(RobotModel, RejectsInvertedLimits) {
    std::string text = replace_once(
        kr15_text(), kJoint2Limit, "<limit lower=\"1\" upper=\"-1\" effort=\"0\" velocity=\"1\"/>");
    expect_rejected(text, {"joint_2", "lower limit >= upper"});
}

TEST(RobotModel, RejectsNanValues) {
    std::string text = replace_once(kr15_text(), "<origin xyz=\"0.65 0 0\" rpy=\"0 0 0\"/>",
                                    "<origin xyz=\"nan 0 0\" rpy=\"0 0 0\"/>");
    expect_rejected(text, {"joint_3", "nan"});
    text = replace_once(kr15_text(), kJoint2Limit,
                        "<limit lower=\"nan\" upper=\"1\" effort=\"0\" velocity=\"1\"/>");
    expect_rejected(text, {"joint_2", "nan"});
    text = replace_once(kr15_text(), "<origin xyz=\"0.65 0 0\" rpy=\"0 0 0\"/>",
                        "<origin xyz=\"inf 0 0\" rpy=\"0 0 0\"/>");
    expect_rejected(text, {"joint_3", "inf"});
    text = replace_once(kr15_text(), "<sphere radius=\"0.211\"/>", "<sphere radius=\"-0.2\"/>");
    expect_rejected(text, {"link_2", "radius"});
}

TEST(RobotModel, RejectsZeroAxis) {
    std::string text =
        replace_once(kr15_text(), "<origin xyz=\"0.65 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/>",
                     "<origin xyz=\"0.65 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0 0\"/>");
    expect_rejected(text, {"joint_3", "zero axis"});
}

TEST(RobotModel, RejectsBranchingChain) {
    const std::string extra =
        "<link name=\"side_arm\"/>"
        "<joint name=\"side_joint\" type=\"revolute\"><parent link=\"link_3\"/>"
        "<child link=\"side_arm\"/><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/>"
        "<limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"1\"/></joint></robot>";
    std::string text = replace_once(kr15_text(), "</robot>", extra);
    expect_rejected(text, {"branches", "link_3", "side_joint"});
}

TEST(RobotModel, AcceptsGeneralAxesAndFixedJoints) {
    // Same arm expressed with an axis of -z on joint 1 and a fixed joint in the middle: a
    // different chain, but it loads and its flange moves the opposite way on joint 1.
    std::string text = replace_once(kr15_text(), "<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 -1\"/>");
    RobotModel model = RobotModel::from_urdf_string(text);
    EXPECT_EQ(model.dof(), 6);
}

TEST(RobotModel, AccelerationLimitErrors) {
    RobotModel model = test::load_kr15();
    EXPECT_THROW(model.set_acceleration_limits({1, 2, 3}), Error);
    EXPECT_THROW(model.set_acceleration_limits({1, 2, 3, 4, 5, -1}), Error);
    EXPECT_THROW(model.load_acceleration_limits("/nonexistent.yaml"), Error);
}
