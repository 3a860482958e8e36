// NurbsCurve against an independent reference written here: Cox-de Boor recursion for the basis,
// the recursive derivative formula of B-spline basis functions, the homogeneous (4D) curve and
// the explicit quotient rule for the rational derivatives. Also finite differences, exact arc
// lengths (line, quarter and full circle), validation and the no-allocation guarantee.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "test_assertions.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/path/nurbs.hpp"

// Inside trajswarm::test: the library's types and the shared test helpers without using-lists.
namespace trajswarm::test {
namespace {

using Eigen::Vector3d;

// ---- Independent reference -------------------------------------------------------------------

struct Reference {
    int degree;
    std::vector<double> knots;
    std::vector<Vector3d> points;
    std::vector<double> weights;

    // Index of the degree-0 interval containing u: half-open, except that the domain end belongs
    // to the last non-empty interval (the curve's value there is the limit from the left).
    int interval(double u) const {
        const int n = static_cast<int>(points.size());
        int last_nonempty = degree;
        for (int i = degree; i < n; ++i) {
            if (knots[i] < knots[i + 1])
                last_nonempty = i;
        }
        if (u >= knots[n])
            return last_nonempty;
        for (int i = degree; i < n; ++i) {
            if (knots[i] <= u && u < knots[i + 1])
                return i;
        }
        return degree;
    }

    // r-th derivative of N_{i,k} by Cox-de Boor (r = 0) and the derivative recursion
    // D^r N_{i,k} = k (D^{r-1} N_{i,k-1} / (U_{i+k} - U_i) - D^{r-1} N_{i+1,k-1} / (U_{i+k+1} -
    // U_{i+1})), with 0/0 = 0.
    double basis(int i, int k, int r, double u, int active) const {
        if (k == 0)
            return (r == 0 && i == active) ? 1.0 : 0.0;
        const double d1 = knots[i + k] - knots[i];
        const double d2 = knots[i + k + 1] - knots[i + 1];
        double value = 0.0;
        if (r == 0) {
            if (d1 > 0)
                value += (u - knots[i]) / d1 * basis(i, k - 1, 0, u, active);
            if (d2 > 0)
                value += (knots[i + k + 1] - u) / d2 * basis(i + 1, k - 1, 0, u, active);
        } else {
            if (d1 > 0)
                value += k * basis(i, k - 1, r - 1, u, active) / d1;
            if (d2 > 0)
                value -= k * basis(i + 1, k - 1, r - 1, u, active) / d2;
        }
        return value;
    }

    // Rational derivatives 0..3 from the homogeneous curve A = sum N w P, W = sum N w by the
    // explicit quotient rule; scale[k] is the sum of the magnitudes of the quotient-rule terms,
    // the yardstick for rounding error in C^(k).
    void derivatives(double u, Vector3d* c, double* scale) const {
        const int active = interval(u);
        Eigen::Vector4d h[4];
        for (int r = 0; r < 4; ++r) {
            h[r].setZero();
            for (std::size_t i = 0; i < points.size(); ++i) {
                const double n = basis(static_cast<int>(i), degree, r, u, active);
                h[r].head<3>() += n * weights[i] * points[i];
                h[r][3] += n * weights[i];
            }
        }
        const Vector3d a0 = h[0].head<3>(), a1 = h[1].head<3>(), a2 = h[2].head<3>(),
                       a3 = h[3].head<3>();
        const double w = h[0][3], w1 = h[1][3], w2 = h[2][3], w3 = h[3][3];
        const double w_2 = w * w, w_3 = w_2 * w, w_4 = w_3 * w;
        c[0] = a0 / w;
        scale[0] = a0.norm() / w;
        c[1] = a1 / w - a0 * w1 / w_2;
        scale[1] = a1.norm() / w + a0.norm() * std::abs(w1) / w_2;
        c[2] = a2 / w - 2 * a1 * w1 / w_2 - a0 * w2 / w_2 + 2 * a0 * w1 * w1 / w_3;
        scale[2] = a2.norm() / w + 2 * a1.norm() * std::abs(w1) / w_2 +
                   a0.norm() * std::abs(w2) / w_2 + 2 * a0.norm() * w1 * w1 / w_3;
        c[3] = a3 / w - 3 * a2 * w1 / w_2 - 3 * a1 * w2 / w_2 + 6 * a1 * w1 * w1 / w_3 -
               a0 * w3 / w_2 + 6 * a0 * w1 * w2 / w_3 - 6 * a0 * w1 * w1 * w1 / w_4;
        scale[3] = a3.norm() / w + 3 * a2.norm() * std::abs(w1) / w_2 +
                   3 * a1.norm() * std::abs(w2) / w_2 + 6 * a1.norm() * w1 * w1 / w_3 +
                   a0.norm() * std::abs(w3) / w_2 + 6 * a0.norm() * std::abs(w1 * w2) / w_3 +
                   6 * a0.norm() * std::abs(w1 * w1 * w1) / w_4;
    }
};

// Random clamped curve on [0, 1]: non-uniform interior knots (sometimes one repeated), weights
// in [0.3, 3], control points in [-1, 1]^3.
Reference random_reference(int degree, std::mt19937& rng) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Reference ref;
    ref.degree = degree;
    const int n = degree + 1 + static_cast<int>(rng() % 8);
    const int n_interior = n - degree - 1;
    std::vector<double> steps(static_cast<std::size_t>(n_interior + 1));
    for (double& s : steps)
        s = 0.2 + unit(rng);
    double total = 0;
    for (double s : steps)
        total += s;
    ref.knots.assign(static_cast<std::size_t>(degree + 1), 0.0);
    double cumulative = 0;
    for (int j = 0; j < n_interior; ++j) {
        cumulative += steps[j];
        ref.knots.push_back(cumulative / total);
    }
    if (n_interior >= 2 && unit(rng) < 0.3)
        ref.knots[degree + 2] = ref.knots[degree + 1];
    ref.knots.insert(ref.knots.end(), static_cast<std::size_t>(degree + 1), 1.0);
    for (int i = 0; i < n; ++i) {
        ref.points.push_back(Vector3d(2 * unit(rng) - 1, 2 * unit(rng) - 1, 2 * unit(rng) - 1));
        ref.weights.push_back(0.3 + 2.7 * unit(rng));
    }
    return ref;
}

NurbsCurve make_curve(const Reference& ref) {
    return NurbsCurve(ref.degree, ref.knots, ref.points, ref.weights);
}

// ---- Tests -------------------------------------------------------------------------------------

TEST(NurbsCurve, ClampedUniformKnots) {
    const std::vector<double> knots = NurbsCurve::clamped_uniform_knots(6, 3);
    const std::vector<double> expected = {0, 0, 0, 0, 1.0 / 3, 2.0 / 3, 1, 1, 1, 1};
    ASSERT_EQ(knots.size(), expected.size());
    for (std::size_t i = 0; i < knots.size(); ++i)
        EXPECT_DOUBLE_EQ(knots[i], expected[i]);
    EXPECT_EQ(NurbsCurve::clamped_uniform_knots(3, 2), (std::vector<double>{0, 0, 0, 1, 1, 1}));
    EXPECT_THROW(NurbsCurve::clamped_uniform_knots(3, 3), Error);
    EXPECT_THROW(NurbsCurve::clamped_uniform_knots(5, 1), Error);
}

TEST(NurbsCurve, SpanAndBasisMatchCoxDeBoorAndSumToOne) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int degree = 2; degree <= 5; ++degree) {
        for (int c = 0; c < 20; ++c) {
            const Reference ref = random_reference(degree, rng);
            const NurbsCurve curve = make_curve(ref);
            for (int s = 0; s < 200; ++s) {
                const double u = s == 0 ? 0.0 : (s == 1 ? 1.0 : unit(rng));
                const int span = curve.find_span(u);
                ASSERT_EQ(span, ref.interval(u)) << "u=" << u;
                double basis[NurbsCurve::kMaxDegree + 1];
                curve.basis_functions(span, u, basis);
                double ders[NurbsCurve::kMaxDerivativeOrder + 1][NurbsCurve::kMaxDegree + 1];
                curve.basis_function_derivatives(span, u, 3, ders);
                double sum = 0;
                for (int j = 0; j <= degree; ++j) {
                    const int i = span - degree + j;
                    sum += basis[j];
                    EXPECT_GE(basis[j], 0.0);
                    EXPECT_NEAR(basis[j], ref.basis(i, degree, 0, u, span), 1e-14);
                    for (int r = 0; r <= 3; ++r) {
                        const double expected = ref.basis(i, degree, r, u, span);
                        EXPECT_NEAR(ders[r][j], expected, 1e-12 * std::max(1.0, std::abs(expected)))
                            << "degree " << degree << " order " << r;
                    }
                }
                EXPECT_NEAR(sum, 1.0, 1e-14);
            }
        }
    }
}

// Points and derivatives 1..3 at 10,000 random parameters per degree. Tolerance: 1e-12 times the
// sum of the magnitudes of the quotient-rule terms of that derivative (the rounding yardstick;
// for order 0 that is |C|, otherwise at least |C^(k)|).
TEST(NurbsCurve, PointsAndDerivativesMatchHomogeneousReference) {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int degree = 2; degree <= 5; ++degree) {
        double worst = 0;
        for (int c = 0; c < 100; ++c) {
            const Reference ref = random_reference(degree, rng);
            const NurbsCurve curve = make_curve(ref);
            for (int s = 0; s < 100; ++s) {
                const double u = unit(rng);
                Vector3d expected[4];
                double scale[4];
                ref.derivatives(u, expected, scale);
                Vector3d actual[4];
                curve.derivatives(u, 3, actual);
                const Vector3d p = curve.point(u);
                ASSERT_LE((p - expected[0]).norm(), 1e-12 * std::max(1.0, scale[0]));
                for (int k = 0; k <= 3; ++k) {
                    const double error = (actual[k] - expected[k]).norm() / std::max(1.0, scale[k]);
                    worst = std::max(worst, error);
                    ASSERT_LE(error, 1e-12) << "degree " << degree << " order " << k << " u=" << u;
                }
            }
        }
        RecordProperty("worst_relative_error_degree_" + std::to_string(degree), scientific(worst));
    }
}

TEST(NurbsCurve, DomainEndsAreInterpolatedAndClamped) {
    std::mt19937 rng(3);
    const Reference ref = random_reference(4, rng);
    const NurbsCurve curve = make_curve(ref);
    EXPECT_LE((curve.point(0.0) - ref.points.front()).norm(), 1e-15);
    EXPECT_LE((curve.point(1.0) - ref.points.back()).norm(), 1e-15);
    EXPECT_EQ(curve.point(-0.5), curve.point(0.0));
    EXPECT_EQ(curve.point(1.5), curve.point(1.0));
    Vector3d expected[4];
    double scale[4];
    ref.derivatives(1.0, expected, scale);
    Vector3d actual[4];
    curve.derivatives(1.0, 3, actual);
    for (int k = 0; k <= 3; ++k)
        EXPECT_LE((actual[k] - expected[k]).norm(), 1e-12 * scale[k]);
}

// Fourth-order central differences of the (k-1)-th derivative approximate the k-th away from
// knots. The step follows the local feature size (span length, |C'|/|C''|, |C''|/|C'''|):
// uneven weights can make the curve turn sharply within a small part of a span.
TEST(NurbsCurve, DerivativesMatchFiniteDifferences) {
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int checked = 0;
    for (int degree = 2; degree <= 5; ++degree) {
        for (int c = 0; c < 20; ++c) {
            const Reference ref = random_reference(degree, rng);
            const NurbsCurve curve = make_curve(ref);
            for (int s = 0; s < 50; ++s) {
                const double u = unit(rng);
                const int span = curve.find_span(u);
                Vector3d at[4], m2[4], m1[4], p1[4], p2[4];
                curve.derivatives(u, 3, at);
                double feature = ref.knots[span + 1] - ref.knots[span];
                for (int k = 1; k < 3; ++k) {
                    if (at[k + 1].norm() > 0) {
                        feature = std::min(feature, at[k].norm() / at[k + 1].norm());
                    }
                }
                const double h = 1e-3 * feature;
                if (u - 2 * h <= ref.knots[span] || u + 2 * h >= ref.knots[span + 1])
                    continue;
                curve.derivatives(u - 2 * h, 3, m2);
                curve.derivatives(u - h, 3, m1);
                curve.derivatives(u + h, 3, p1);
                curve.derivatives(u + 2 * h, 3, p2);
                for (int k = 1; k <= 3; ++k) {
                    const Vector3d fd =
                        (m2[k - 1] - 8 * m1[k - 1] + 8 * p1[k - 1] - p2[k - 1]) / (12 * h);
                    EXPECT_LE((fd - at[k]).norm(), 1e-6 * std::max(1.0, at[k].norm()))
                        << "degree " << degree << " order " << k << " u=" << u;
                }
                ++checked;
            }
        }
    }
    EXPECT_GT(checked, 3000);
}

// Control points in order on a segment: the curve runs monotonically along it, so every arc
// length equals the chord between its end points.
TEST(NurbsCurve, ArcLengthOfStraightLineIsTheChord) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int degree = 2; degree <= 5; ++degree) {
        for (int c = 0; c < 10; ++c) {
            Reference ref = random_reference(degree, rng);
            const Vector3d a(unit(rng), unit(rng), unit(rng));
            const Vector3d b = a + Vector3d(1 + unit(rng), -unit(rng), 2 * unit(rng));
            std::vector<double> s(ref.points.size());
            for (double& v : s)
                v = unit(rng);
            std::sort(s.begin(), s.end());
            s.front() = 0;
            s.back() = 1;
            for (std::size_t i = 0; i < s.size(); ++i)
                ref.points[i] = a + s[i] * (b - a);
            const NurbsCurve curve = make_curve(ref);
            EXPECT_NEAR(curve.arc_length(), (b - a).norm(), 1e-10 * (b - a).norm());
            EXPECT_NEAR(curve.arc_length(0.0, 1.0), (b - a).norm(), 1e-10 * (b - a).norm());
            const double u0 = unit(rng), u1 = unit(rng);
            const double chord = (curve.point(u1) - curve.point(u0)).norm();
            EXPECT_NEAR(curve.arc_length(u0, u1), chord, 1e-10 * (b - a).norm());
            EXPECT_EQ(curve.arc_length(u0, u1), curve.arc_length(u1, u0));
            EXPECT_EQ(curve.arc_length(0.3, 0.3), 0.0);
        }
    }
}

TEST(NurbsCurve, ArcLengthOfRationalQuarterCircle) {
    const double r = 2.5;
    const NurbsCurve quarter(2, {0, 0, 0, 1, 1, 1},
                             {Vector3d(r, 0, 0), Vector3d(r, r, 0), Vector3d(0, r, 0)},
                             {1.0, std::sqrt(2.0) / 2, 1.0});
    EXPECT_NEAR(quarter.arc_length(), M_PI / 2 * r, 1e-10);
    EXPECT_NEAR(quarter.arc_length(0.0, 0.5), M_PI / 4 * r, 1e-10);  // symmetric parametrisation
    for (int i = 0; i <= 100; ++i)
        EXPECT_NEAR(quarter.point(i / 100.0).norm(), r, 1e-14);
}

// Nine-point full circle: interior knots of multiplicity 2 (= degree), so the curve is only C0 in
// parameter at the knots while being a smooth circle.
TEST(NurbsCurve, ArcLengthOfRationalFullCircleWithDoubleKnots) {
    const double r = 0.7;
    const double w = std::sqrt(2.0) / 2;
    const NurbsCurve circle(2, {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1},
                            {Vector3d(r, 0, 1), Vector3d(r, r, 1), Vector3d(0, r, 1),
                             Vector3d(-r, r, 1), Vector3d(-r, 0, 1), Vector3d(-r, -r, 1),
                             Vector3d(0, -r, 1), Vector3d(r, -r, 1), Vector3d(r, 0, 1)},
                            {1, w, 1, w, 1, w, 1, w, 1});
    EXPECT_NEAR(circle.arc_length(), 2 * M_PI * r, 1e-10);
    EXPECT_NEAR(circle.arc_length(0.25, 0.75), M_PI * r, 1e-10);
    EXPECT_NEAR(circle.arc_length(0.1, 0.35), circle.arc_length(0.6, 0.85), 1e-12);
    for (int i = 0; i <= 100; ++i) {
        const Vector3d p = circle.point(i / 100.0);
        EXPECT_NEAR(std::hypot(p.x(), p.y()), r, 1e-14);
        EXPECT_NEAR(p.z(), 1.0, 1e-15);
    }
}

TEST(NurbsCurve, InPlaceMutatorsChangeTheCurve) {
    std::mt19937 rng(5);
    Reference ref = random_reference(3, rng);
    NurbsCurve curve = make_curve(ref);
    const Vector3d* storage = curve.control_points().data();
    ref.points[2] = Vector3d(4, 5, 6);
    ref.weights[3] = 2.5;
    curve.control_point(2) = ref.points[2];
    curve.set_weight(3, 2.5);
    EXPECT_EQ(curve.control_points().data(), storage);
    Vector3d expected[4];
    double scale[4];
    ref.derivatives(0.4, expected, scale);
    EXPECT_LE((curve.point(0.4) - expected[0]).norm(), 1e-12 * scale[0]);
    EXPECT_TRUE(throws_error_containing([&] { curve.set_weight(1, 0.0); }, "weight 1"));
    EXPECT_TRUE(throws_error_containing([&] { curve.set_weight(1, NAN); }, "weight 1"));
}

TEST(NurbsCurve, EvaluationDoesNotAllocate) {
    std::mt19937 rng(8);
    const NurbsCurve curve = make_curve(random_reference(5, rng));
    Vector3d out[4];
    double basis[NurbsCurve::kMaxDegree + 1];
    double sink = 0;
    const long before = allocation_count();
    for (int i = 0; i <= 100; ++i) {
        const double u = i / 100.0;
        sink += curve.point(u).x();
        curve.derivatives(u, 3, out);
        curve.basis_functions(curve.find_span(u), u, basis);
        sink += out[3].y() + basis[0];
    }
    sink += curve.arc_length(0.1, 0.9);
    EXPECT_EQ(allocation_count(), before);
    EXPECT_TRUE(std::isfinite(sink));
}

TEST(NurbsCurve, InvalidConstructionsThrowNamingTheProblem) {
    const std::vector<Vector3d> pts = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(1, 1, 0),
                                       Vector3d(0, 1, 0)};
    const std::vector<double> ones(4, 1.0);
    const std::vector<double> knots = {0, 0, 0, 0.5, 1, 1, 1};
    EXPECT_NO_THROW(NurbsCurve(2, knots, pts, ones));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(1, {0, 0, 0.3, 0.6, 1, 1}, pts, ones);
        },
        "degree 1"));
    EXPECT_TRUE(throws_error_containing(
        [&] { NurbsCurve(8, std::vector<double>(13, 0.0), pts, ones); }, "degree 8"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, {0, 0, 0, 1, 1, 1}, pts, ones);
        },
        "knot vector has 6 knots"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, {0, 0, 0, 0.7, 0.5, 1, 1}, pts, ones);
        },
        "decreases"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, {0, 0, 0.1, 0.5, 1, 1, 1}, pts, ones);
        },
        "not clamped"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, {0, 0, 0, 0.5, 0.9, 1, 1}, pts, ones);
        },
        "not clamped"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, {0, 0, 0, NAN, 1, 1, 1}, pts, ones);
        },
        "knot 3"));
    const std::vector<Vector3d> six(6, Vector3d(1, 2, 3));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, {0, 0, 0, 0.5, 0.5, 0.5, 1, 1, 1}, six, std::vector<double>(6, 1.0));
        },
        "multiplicity"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, knots, pts, {1, 1, 1});
        },
        "3 weights"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, knots, pts, {1, 0, 1, 1});
        },
        "weight 1"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, knots, pts, {1, 1, -2, 1});
        },
        "weight 2"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, knots, pts, {1, 1, 1, INFINITY});
        },
        "weight 3"));
    std::vector<Vector3d> bad_pts = pts;
    bad_pts[1].y() = NAN;
    EXPECT_TRUE(
        throws_error_containing([&] { NurbsCurve(2, knots, bad_pts, ones); }, "control point 1"));
    EXPECT_TRUE(throws_error_containing(
        [&] {
            NurbsCurve(2, {0, 0, 0, 1}, {Vector3d::Zero()}, {1.0});
        },
        "at least 3"));
    const NurbsCurve curve(2, knots, pts, ones);
    Vector3d out[5];
    EXPECT_TRUE(throws_error_containing([&] { curve.derivatives(0.5, 4, out); }, "order 4"));
}

}  // namespace
}  // namespace trajswarm::test
