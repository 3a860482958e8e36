// PathModel: exact interpolation of the imposed positions for random specs and random decision
// vectors, smoothness at the vias, SLERP orientations checked through rotation angles, the
// initial guess against the polyline, spec/x validation, determinism and no allocation in build.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "test_assertions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/path/nurbs.hpp"
#include "trajswarm/path/path_model.hpp"
#include "trajswarm/spatial/pose.hpp"

namespace {

using trajswarm::test::scientific;
using trajswarm::test::throws_error_containing;

using Eigen::Quaterniond;
using Eigen::Vector3d;
using Eigen::VectorXd;
using trajswarm::NurbsCurve;
using trajswarm::PathModel;
using trajswarm::PathSpec;
using trajswarm::Pose;

Quaterniond random_quaternion(std::mt19937& rng) {
    std::normal_distribution<double> normal(0.0, 1.0);
    Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    return q;  // deliberately not normalised: the model must normalise
}

PathSpec random_spec(int n_vias, int degree, int extra_free, std::mt19937& rng) {
    std::uniform_real_distribution<double> coord(-0.8, 0.8);
    PathSpec spec;
    for (int i = 0; i < n_vias + 2; ++i) {
        Pose pose;
        pose.position = Vector3d(coord(rng), coord(rng), coord(rng));
        pose.orientation = random_quaternion(rng);
        spec.imposed.push_back(pose);
    }
    spec.degree = degree;
    spec.free_control_points = PathModel::required_free_control_points(n_vias, degree) + extra_free;
    spec.workspace_min = Vector3d::Constant(-1.0);
    spec.workspace_max = Vector3d::Constant(1.0);
    return spec;
}

VectorXd random_x(const PathModel& model, std::mt19937& rng) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    VectorXd x(model.dimension());
    for (int i = 0; i < x.size(); ++i) {
        x[i] = model.lower_bounds()[i] +
               unit(rng) * (model.upper_bounds()[i] - model.lower_bounds()[i]);
    }
    return x;
}

double distance_to_segment(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
    const Vector3d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (p - (a + t * ab)).norm();
}

double distance_to_polyline(const Vector3d& p, const PathSpec& spec) {
    double best = INFINITY;
    for (std::size_t s = 0; s + 1 < spec.imposed.size(); ++s) {
        best = std::min(
            best, distance_to_segment(p, spec.imposed[s].position, spec.imposed[s + 1].position));
    }
    return best;
}

double quaternion_distance_up_to_sign(const Quaterniond& a, const Quaterniond& b) {
    return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

// ---- Layout ------------------------------------------------------------------------------------

TEST(PathModel, RequiredFreeControlPoints) {
    EXPECT_EQ(PathModel::required_free_control_points(0, 2), 1);  // 3 points for degree 2
    EXPECT_EQ(PathModel::required_free_control_points(0, 3), 2);
    EXPECT_EQ(PathModel::required_free_control_points(1, 3), 2);  // one before, one after
    EXPECT_EQ(PathModel::required_free_control_points(2, 3), 5);  // + degree between
    EXPECT_EQ(PathModel::required_free_control_points(3, 2), 6);
    EXPECT_EQ(PathModel::required_free_control_points(1, 5), 3);  // degree + 1 points in total
}

TEST(PathModel, LayoutSeparatesViaEquations) {
    std::mt19937 rng(1);
    for (int n_vias = 0; n_vias <= 3; ++n_vias) {
        for (int degree = 2; degree <= 5; ++degree) {
            for (int extra = 0; extra <= 4; ++extra) {
                const PathModel model(random_spec(n_vias, degree, extra, rng));
                const int n = model.num_control_points();
                const int n_free = model.spec().free_control_points;
                EXPECT_EQ(n, 2 + n_vias + n_free);
                EXPECT_EQ(model.dimension(), 3 * n_free + n - 2);
                ASSERT_EQ(static_cast<int>(model.dependent_indices().size()), n_vias);
                ASSERT_EQ(static_cast<int>(model.free_indices().size()), n_free);
                const std::vector<int>& dep = model.dependent_indices();
                for (int v = 0; v < n_vias; ++v) {
                    EXPECT_GE(dep[v], 2);
                    EXPECT_LE(dep[v], n - 3);
                    if (v > 0) {
                        EXPECT_GE(dep[v] - dep[v - 1], degree + 1);
                    }
                }
                const std::vector<double>& u = model.imposed_parameters();
                ASSERT_EQ(u.size(), static_cast<std::size_t>(n_vias + 2));
                EXPECT_EQ(u.front(), 0.0);
                EXPECT_EQ(u.back(), 1.0);
                for (std::size_t i = 1; i < u.size(); ++i)
                    EXPECT_LT(u[i - 1], u[i]);
            }
        }
    }
}

// Extra free points go where the chord is: a long first segment pushes the via parameter up.
TEST(PathModel, ExtraFreePointsFollowChordLength) {
    PathSpec spec;
    spec.imposed.resize(3);
    spec.imposed[0].position = Vector3d(0, 0, 0);
    spec.imposed[1].position = Vector3d(1.0, 0, 0);
    spec.imposed[2].position = Vector3d(1.0, 0.1, 0);
    spec.degree = 3;
    spec.free_control_points = 2 + 8;
    spec.workspace_min = Vector3d::Constant(-2);
    spec.workspace_max = Vector3d::Constant(2);
    const PathModel model(spec);
    EXPECT_GT(model.imposed_parameters()[1], 0.7);
    std::swap(spec.imposed[0].position, spec.imposed[2].position);
    EXPECT_LT(PathModel(spec).imposed_parameters()[1], 0.3);
}

// ---- Interpolation and smoothness --------------------------------------------------------------

TEST(PathModel, CurvePassesThroughEveryImposedPosition) {
    std::mt19937 rng(2024);
    double worst = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const int n_vias = 1 + static_cast<int>(rng() % 3);
        const int degree = 2 + static_cast<int>(rng() % 4);
        const PathModel model(random_spec(n_vias, degree, static_cast<int>(rng() % 5), rng));
        NurbsCurve curve = model.make_curve();
        for (int sample = 0; sample < 20; ++sample) {
            const VectorXd x = random_x(model, rng);
            model.build(x, curve);
            for (std::size_t i = 0; i < model.spec().imposed.size(); ++i) {
                const double u = model.imposed_parameters()[i];
                const double error = (curve.point(u) - model.spec().imposed[i].position).norm();
                worst = std::max(worst, error);
                ASSERT_LE(error, 1e-9) << "trial " << trial << " pose " << i;
            }
            // Endpoints fixed with weight 1; free points and weights come from x.
            EXPECT_EQ(curve.weight(0), 1.0);
            EXPECT_EQ(curve.weight(model.num_control_points() - 1), 1.0);
            for (std::size_t k = 0; k < model.free_indices().size(); ++k) {
                EXPECT_EQ(curve.control_point(model.free_indices()[k]),
                          Vector3d(x.segment<3>(3 * k)));
            }
        }
    }
    RecordProperty("worst_interpolation_error", scientific(worst));
}

// At a via the spans on either side give the same derivatives up to order min(3, degree - 1).
// Vias sit at Greville abscissae, which are knots for odd degrees: there the two spans differ and
// the check is a real one-sided comparison; for even degrees it is checked across u_v +- 1e-7.
TEST(PathModel, DerivativesAreContinuousAtVias) {
    std::mt19937 rng(77);
    int vias_on_knots = 0;
    for (int trial = 0; trial < 200; ++trial) {
        const int n_vias = 1 + static_cast<int>(rng() % 3);
        const int degree = 2 + static_cast<int>(rng() % 4);
        const PathModel model(random_spec(n_vias, degree, static_cast<int>(rng() % 5), rng));
        NurbsCurve curve = model.make_curve();
        model.build(random_x(model, rng), curve);
        const int order = std::min(3, degree - 1);
        for (int v = 1; v <= n_vias; ++v) {
            const double u = model.imposed_parameters()[v];
            const int right = curve.find_span(u);
            const int left = curve.knots()[right] == u ? right - 1 : right;
            Vector3d from_left[4], from_right[4];
            curve.derivatives_in_span(left, u, order, from_left);
            curve.derivatives_in_span(right, u, order, from_right);
            if (left != right)
                ++vias_on_knots;
            for (int k = 0; k <= order; ++k) {
                EXPECT_LE((from_left[k] - from_right[k]).norm(), 1e-9 * (1 + from_right[k].norm()))
                    << "degree " << degree << " order " << k;
            }
            // Across the via: the jump over 2 delta is bounded by the next derivative.
            const double delta = 1e-7;
            Vector3d below[4], above[4];
            curve.derivatives(u - delta, 3, below);
            curve.derivatives(u + delta, 3, above);
            for (int k = 1; k <= std::min(2, order); ++k) {
                const double bound =
                    2 * delta * 1.01 * std::max(below[k + 1].norm(), above[k + 1].norm());
                EXPECT_LE((above[k] - below[k]).norm(), bound + 1e-9 * (1 + above[k].norm()))
                    << "degree " << degree << " order " << k;
            }
        }
    }
    EXPECT_GT(vias_on_knots, 50);
}

// ---- Orientation -------------------------------------------------------------------------------

// Body angular velocity of orientation_at by central differences in u.
Vector3d angular_rate(const PathModel& model, double u, double h) {
    const Quaterniond before = model.orientation_at(u - h);
    const Quaterniond after = model.orientation_at(u + h);
    const Eigen::AngleAxisd step(before.conjugate() * after);
    return step.axis() * step.angle() / (2 * h);
}

TEST(PathModel, DirectMoveOrientationIsConstantRateSlerp) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int trial = 0; trial < 100; ++trial) {
        const PathModel model(random_spec(0, 3, 1, rng));
        const Eigen::Matrix3d r0 = model.spec().imposed[0].orientation.toRotationMatrix();
        const Eigen::Matrix3d r1 = model.spec().imposed[1].orientation.toRotationMatrix();
        const double total = trajswarm::rotation_angle_between(r0, r1);
        for (int sample = 0; sample < 200; ++sample) {
            const double t = unit(rng);
            const Quaterniond q = model.orientation_at(t);
            EXPECT_NEAR(q.norm(), 1.0, 1e-12);
            const Eigen::Matrix3d r = q.toRotationMatrix();
            EXPECT_NEAR(trajswarm::rotation_angle_between(r0, r), t * total, 1e-9);
            EXPECT_NEAR(trajswarm::rotation_angle_between(r, r1), (1 - t) * total, 1e-9);
        }
    }
}

// Through vias the orientation is exact at every imposed pose and smooth across it: the angular
// velocity (and its rate) on both sides of a via agree, where a SLERP per segment has a corner
// (the regression: the tool nearly stopped at every via, 0.09 against 1.4 m/s).
TEST(PathModel, OrientationThroughViasIsExactAndSmooth) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double worst_rate_jump = 0, worst_acceleration_jump = 0, typical_rate = 0;
    int vias_checked = 0;
    for (int trial = 0; trial < 100; ++trial) {
        const int n_vias = 1 + static_cast<int>(rng() % 4);
        const PathModel model(random_spec(n_vias, 3, 1, rng));
        const std::vector<double>& u = model.imposed_parameters();
        for (std::size_t i = 0; i < u.size(); ++i) {
            const Quaterniond expected = model.spec().imposed[i].orientation;
            EXPECT_LE(quaternion_distance_up_to_sign(model.orientation_at(u[i]), expected), 1e-12);
        }
        for (int sample = 0; sample < 200; ++sample)
            EXPECT_NEAR(model.orientation_at(unit(rng)).norm(), 1.0, 1e-12);
        const double h = 1e-5;
        for (std::size_t i = 1; i + 1 < u.size(); ++i) {
            // One-sided rates just before and just after the via.
            const Vector3d left = angular_rate(model, u[i] - 2 * h, h);
            const Vector3d right = angular_rate(model, u[i] + 2 * h, h);
            const Vector3d left_acc =
                (angular_rate(model, u[i] - 2 * h, h) - angular_rate(model, u[i] - 6 * h, h)) /
                (4 * h);
            const Vector3d right_acc =
                (angular_rate(model, u[i] + 6 * h, h) - angular_rate(model, u[i] + 2 * h, h)) /
                (4 * h);
            const double scale = std::max(1.0, left.norm());
            worst_rate_jump = std::max(worst_rate_jump, (left - right).norm() / scale);
            worst_acceleration_jump =
                std::max(worst_acceleration_jump,
                         (left_acc - right_acc).norm() / std::max(1.0, left_acc.norm()));
            typical_rate = std::max(typical_rate, left.norm());
            ++vias_checked;
        }
    }
    EXPECT_GT(vias_checked, 150);
    EXPECT_GT(typical_rate, 1.0);  // the test orientations really turn
    // Differences over 4h = 4e-5 of the parameter: continuous up to that step.
    EXPECT_LT(worst_rate_jump, 1e-2);  // a SLERP corner is of order 1
    EXPECT_LT(worst_acceleration_jump, 5e-2);
}

TEST(PathModel, OrientationIgnoresQuaternionSign) {
    std::mt19937 rng(6);
    PathSpec spec = random_spec(1, 3, 2, rng);
    const PathModel model(spec);
    spec.imposed[1].orientation.coeffs() *= -1.0;
    spec.imposed[2].orientation.coeffs() *= -3.0;  // and scale
    const PathModel flipped(spec);
    for (int i = 0; i <= 50; ++i) {
        const double u = i / 50.0;
        EXPECT_LE(
            quaternion_distance_up_to_sign(model.orientation_at(u), flipped.orientation_at(u)),
            1e-12);
    }
}

TEST(PathModel, OrientationNearlyEqualImposedOrientations) {
    PathSpec spec;
    spec.imposed.resize(2);
    spec.imposed[1].position = Vector3d(1, 0, 0);
    spec.imposed[1].orientation = Quaterniond(Eigen::AngleAxisd(1e-10, Vector3d::UnitZ()));
    spec.free_control_points = 2;
    spec.workspace_min = Vector3d::Constant(-2);
    spec.workspace_max = Vector3d::Constant(2);
    const PathModel model(spec);
    const Quaterniond q = model.orientation_at(0.5);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    const Quaterniond expected(Eigen::AngleAxisd(0.5e-10, Vector3d::UnitZ()));
    EXPECT_LE(quaternion_distance_up_to_sign(q, expected), 1e-15);
}

// ---- Initial guess -----------------------------------------------------------------------------

TEST(PathModel, InitialGuessLiesOnThePolyline) {
    std::mt19937 rng(31);
    double worst_ratio = 0;
    for (int trial = 0; trial < 200; ++trial) {
        const int n_vias = static_cast<int>(rng() % 4);
        const int degree = 2 + static_cast<int>(rng() % 4);
        const PathModel model(random_spec(n_vias, degree, static_cast<int>(rng() % 6), rng));
        const VectorXd x0 = model.initial_guess();
        ASSERT_EQ(x0.size(), model.dimension());
        EXPECT_TRUE((x0.array() >= model.lower_bounds().array()).all());
        EXPECT_TRUE((x0.array() <= model.upper_bounds().array()).all());
        const int n_free = static_cast<int>(model.free_indices().size());
        for (int k = 0; k < n_free; ++k) {
            EXPECT_LE(distance_to_polyline(x0.segment<3>(3 * k), model.spec()), 1e-12);
        }
        for (int i = 3 * n_free; i < x0.size(); ++i)
            EXPECT_EQ(x0[i], 1.0);

        NurbsCurve curve = model.make_curve();  // already built from the initial guess
        double longest = 0;
        for (std::size_t s = 0; s + 1 < model.spec().imposed.size(); ++s) {
            longest = std::max(
                longest,
                (model.spec().imposed[s + 1].position - model.spec().imposed[s].position).norm());
        }
        double farthest = 0;
        for (int i = 0; i <= 200; ++i) {
            farthest =
                std::max(farthest, distance_to_polyline(curve.point(i / 200.0), model.spec()));
        }
        worst_ratio = std::max(worst_ratio, farthest / longest);
        EXPECT_LE(farthest, 0.25 * longest) << "trial " << trial;
    }
    RecordProperty("worst_distance_over_longest_segment", scientific(worst_ratio));
}

// Collinear imposed positions in order: the initial curve is exactly on the line.
TEST(PathModel, InitialGuessOnCollinearPosesStaysOnTheLine) {
    std::mt19937 rng(32);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int trial = 0; trial < 50; ++trial) {
        const int n_vias = static_cast<int>(rng() % 4);
        PathSpec spec = random_spec(n_vias, 2 + static_cast<int>(rng() % 4), 3, rng);
        const Vector3d a(-0.5, -0.4, -0.3);  // the line stays inside the workspace box
        const Vector3d direction = Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
        std::vector<double> s(spec.imposed.size());
        for (double& v : s)
            v = unit(rng);
        std::sort(s.begin(), s.end());
        for (std::size_t i = 0; i < s.size(); ++i)
            spec.imposed[i].position = a + s[i] * direction;
        const PathModel model(spec);
        const NurbsCurve curve = model.make_curve();
        for (int i = 0; i <= 100; ++i) {
            const Vector3d p = curve.point(i / 100.0) - a;
            EXPECT_LE((p - p.dot(direction) * direction).norm(), 1e-12);
        }
    }
}

TEST(PathModel, InitialGuessIsClampedIntoTheWorkspace) {
    PathSpec spec;
    spec.imposed.resize(3);
    spec.imposed[0].position = Vector3d(0, 0, 0);
    spec.imposed[1].position = Vector3d(0, 0, 3);  // outside the box
    spec.imposed[2].position = Vector3d(1, 0, 0);
    spec.free_control_points = 6;
    spec.workspace_min = Vector3d::Constant(-1);
    spec.workspace_max = Vector3d::Constant(1);
    spec.weight_min = 1.5;
    spec.weight_max = 2.0;
    const PathModel model(spec);
    const VectorXd x0 = model.initial_guess();
    EXPECT_TRUE((x0.array() >= model.lower_bounds().array()).all());
    EXPECT_TRUE((x0.array() <= model.upper_bounds().array()).all());
    EXPECT_EQ(x0[x0.size() - 1], 1.5);  // weight 1 clamped up to weight_min
    EXPECT_EQ(model.lower_bounds().head<3>(), spec.workspace_min);
    EXPECT_EQ(model.upper_bounds()[x0.size() - 1], 2.0);
    NurbsCurve curve = model.make_curve();
    EXPECT_LE((curve.point(model.imposed_parameters()[1]) - spec.imposed[1].position).norm(), 1e-9);
}

// ---- Validation --------------------------------------------------------------------------------

TEST(PathModel, BadSpecsThrowNamingTheProblem) {
    std::mt19937 rng(9);
    const PathSpec good = random_spec(2, 3, 1, rng);
    EXPECT_NO_THROW(PathModel{good});

    PathSpec spec = good;
    spec.imposed.resize(1);
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "at least 2 imposed poses"));
    spec = good;
    spec.imposed[2].position.x() = NAN;
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "pose 2 (via)"));
    spec = good;
    spec.imposed[1].orientation = Quaterniond(0, 0, 0, 0);
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "pose 1 (via) has a zero-norm"));
    spec = good;
    spec.imposed[3].orientation.x() = INFINITY;
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "pose 3 (goal)"));
    spec = good;
    spec.workspace_min.y() = 2.0;
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "workspace_min exceeds"));
    spec = good;
    spec.workspace_max = PathSpec{}.workspace_max;  // never set
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "workspace"));
    spec = good;
    spec.weight_min = 0.0;
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "weight range"));
    spec = good;
    spec.weight_min = 3.0;
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "weight range"));
    spec = good;
    spec.degree = 1;
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "degree 1"));
    spec.degree = 8;
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "degree 8"));
    spec = good;
    spec.free_control_points = PathModel::required_free_control_points(2, 3) - 1;
    EXPECT_TRUE(throws_error_containing([&] { PathModel{spec}; }, "needs at least 5 free"));
}

TEST(PathModel, BadDecisionVectorsThrowNamingTheProblem) {
    std::mt19937 rng(10);
    const PathModel model(random_spec(1, 3, 2, rng));
    NurbsCurve curve = model.make_curve();
    const VectorXd x = model.initial_guess();
    VectorXd shorter = x.head(x.size() - 1);
    EXPECT_TRUE(throws_error_containing([&] { model.build(shorter, curve); },
                                        "expected " + std::to_string(model.dimension())));
    VectorXd bad = x;
    bad[4] = NAN;
    EXPECT_TRUE(throws_error_containing([&] { model.build(bad, curve); }, "entry 4"));
    bad = x;
    bad[x.size() - 1] = -0.5;
    EXPECT_TRUE(throws_error_containing([&] { model.build(bad, curve); }, "weight"));
    const PathModel other(random_spec(2, 3, 2, rng));
    NurbsCurve wrong = other.make_curve();
    EXPECT_TRUE(throws_error_containing([&] { model.build(x.data(), wrong); }, "make_curve"));
}

// ---- Hot path properties -----------------------------------------------------------------------

TEST(PathModel, RawBuildIsDeterministicAndOverwritesEverything) {
    std::mt19937 rng(11);
    const PathModel model(random_spec(3, 4, 3, rng));
    const VectorXd x = random_x(model, rng);
    NurbsCurve fresh = model.make_curve();
    NurbsCurve reused = model.make_curve();
    model.build(random_x(model, rng).data(), reused);  // leave other values behind first
    model.build(x.data(), fresh);
    model.build(x.data(), reused);
    const std::size_t n = static_cast<std::size_t>(model.num_control_points());
    EXPECT_EQ(std::memcmp(fresh.control_points().data(), reused.control_points().data(),
                          n * sizeof(Vector3d)),
              0);
    EXPECT_EQ(std::memcmp(fresh.weights().data(), reused.weights().data(), n * sizeof(double)), 0);
    const Vector3d p = fresh.point(0.37);
    EXPECT_EQ(std::memcmp(p.data(), reused.point(0.37).data(), sizeof(Vector3d)), 0);
}

TEST(PathModel, RawBuildAndOrientationDoNotAllocate) {
    std::mt19937 rng(12);
    const PathModel model(random_spec(3, 5, 4, rng));
    NurbsCurve curve = model.make_curve();
    std::vector<VectorXd> xs;
    for (int i = 0; i < 10; ++i)
        xs.push_back(random_x(model, rng));
    double sink = 0;
    const long before = trajswarm::test::allocation_count();
    for (const VectorXd& x : xs) {
        model.build(x.data(), curve);
        model.build(x, curve);
        for (int i = 0; i <= 20; ++i) {
            sink += model.orientation_at(i / 20.0).w() + curve.point(i / 20.0).x();
        }
    }
    EXPECT_EQ(trajswarm::test::allocation_count(), before);
    EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
