// NURBS evaluation after The NURBS Book (Piegl & Tiller, 2nd ed.): A2.1 span search, A2.2/A2.3
// basis functions and derivatives, A4.2 rational derivatives. All scratch space is on the stack.
#include "trajswarm/path/nurbs.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "trajswarm/core/error.hpp"

namespace trajswarm {

namespace {

constexpr int kMaxBasis = NurbsCurve::kMaxDegree + 1;

// 16-point Gauss-Legendre rule on [-1, 1]: nodes +-x with weight w.
constexpr int kGaussHalf = 8;
constexpr double kGaussNodes[kGaussHalf] = {
    0.0950125098376374401853193, 0.2816035507792589132304605, 0.4580167776572273863424194,
    0.6178762444026437484466718, 0.7554044083550030338951012, 0.8656312023878317438804679,
    0.9445750230732325760779884, 0.9894009349916499325961542};
constexpr double kGaussWeights[kGaussHalf] = {
    0.1894506104550684962853967, 0.1826034150449235888667637, 0.1691565193950025381893121,
    0.1495959888165767320815017, 0.1246289712555338720524763, 0.0951585116824927848099251,
    0.0622535239386478928628438, 0.0271524594117540948517806};

// Binomial coefficients for the rational correction, orders up to kMaxDerivativeOrder.
// Adaptive arc length: a piece is accepted when splitting it changes its 16-point estimate by
// less than this relative amount (the split estimate is then far more accurate still).
constexpr double kArcLengthTolerance = 1e-12;
constexpr int kArcLengthMaxDepth = 12;

constexpr double kBinomial[4][4] = {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}};

std::string describe_index(const char* what, std::size_t index) {
    std::ostringstream out;
    out << what << " " << index;
    return out.str();
}

}  // namespace

NurbsCurve::NurbsCurve(int degree, std::vector<double> knots,
                       std::vector<Eigen::Vector3d> control_points, std::vector<double> weights)
    : degree_(degree),
      knots_(std::move(knots)),
      control_points_(std::move(control_points)),
      weights_(std::move(weights)) {
    if (degree_ < kMinDegree || degree_ > kMaxDegree) {
        throw Error("NURBS degree " + std::to_string(degree_) + " is not supported (allowed " +
                    std::to_string(kMinDegree) + ".." + std::to_string(kMaxDegree) + ")");
    }
    const std::size_t n = control_points_.size();
    const std::size_t p = static_cast<std::size_t>(degree_);
    if (n < p + 1) {
        throw Error("NURBS of degree " + std::to_string(degree_) + " needs at least " +
                    std::to_string(degree_ + 1) + " control points, got " + std::to_string(n));
    }
    if (weights_.size() != n) {
        throw Error("NURBS has " + std::to_string(weights_.size()) + " weights for " +
                    std::to_string(n) + " control points");
    }
    if (knots_.size() != n + p + 1) {
        throw Error("NURBS knot vector has " + std::to_string(knots_.size()) +
                    " knots, expected control points + degree + 1 = " + std::to_string(n + p + 1));
    }
    for (std::size_t i = 0; i < knots_.size(); ++i) {
        if (!std::isfinite(knots_[i])) {
            throw Error("NURBS " + describe_index("knot", i) + " is not finite");
        }
        if (i > 0 && knots_[i] < knots_[i - 1]) {
            throw Error("NURBS knot vector decreases at " + describe_index("knot", i));
        }
    }
    for (std::size_t i = 1; i <= p; ++i) {
        if (knots_[i] != knots_[0] || knots_[n + p - i] != knots_[n + p]) {
            throw Error("NURBS knot vector is not clamped: the first and last " +
                        std::to_string(p + 1) + " knots must be equal");
        }
    }
    if (!(knots_[p] < knots_[n])) {
        throw Error("NURBS knot vector has an empty parameter domain");
    }
    // Multiplicity above the degree would break the curve (or, at the ends, leave an empty first
    // or last span); the span search relies on this.
    for (std::size_t i = 1; i + p < knots_.size() - 1; ++i) {
        if (knots_[i] == knots_[i + p]) {
            throw Error("NURBS knot value " + std::to_string(knots_[i]) +
                        " has multiplicity above the degree");
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (!control_points_[i].allFinite()) {
            throw Error("NURBS " + describe_index("control point", i) + " is not finite");
        }
        if (!(std::isfinite(weights_[i]) && weights_[i] > 0.0)) {
            throw Error("NURBS " + describe_index("weight", i) +
                        " must be positive and finite, got " + std::to_string(weights_[i]));
        }
    }
}

std::vector<double> NurbsCurve::clamped_uniform_knots(int n_control_points, int degree) {
    if (degree < kMinDegree || degree > kMaxDegree) {
        throw Error("NURBS degree " + std::to_string(degree) + " is not supported (allowed " +
                    std::to_string(kMinDegree) + ".." + std::to_string(kMaxDegree) + ")");
    }
    if (n_control_points < degree + 1) {
        throw Error("NURBS of degree " + std::to_string(degree) + " needs at least " +
                    std::to_string(degree + 1) + " control points, got " +
                    std::to_string(n_control_points));
    }
    const int n_spans = n_control_points - degree;
    std::vector<double> knots(static_cast<std::size_t>(n_control_points + degree + 1), 0.0);
    for (int j = 1; j < n_spans; ++j) {
        knots[static_cast<std::size_t>(degree + j)] = static_cast<double>(j) / n_spans;
    }
    for (int j = n_control_points; j <= n_control_points + degree; ++j) {
        knots[static_cast<std::size_t>(j)] = 1.0;
    }
    return knots;
}

void NurbsCurve::set_weight(int i, double w) {
    if (!(std::isfinite(w) && w > 0.0)) {
        throw Error("NURBS weight " + std::to_string(i) + " must be positive and finite, got " +
                    std::to_string(w));
    }
    weights_[static_cast<std::size_t>(i)] = w;
}

int NurbsCurve::find_span(double u) const {
    const int n = num_control_points() - 1;  // index of the last control point, as in A2.1
    const int p = degree_;
    if (u >= knots_[n + 1])
        return n;  // knots_[n] < knots_[n+1] is guaranteed by validation
    if (u <= knots_[p])
        return p;
    int low = p;
    int high = n + 1;
    int mid = (low + high) / 2;
    while (u < knots_[mid] || u >= knots_[mid + 1]) {
        if (u < knots_[mid]) {
            high = mid;
        } else {
            low = mid;
        }
        mid = (low + high) / 2;
    }
    return mid;
}

void NurbsCurve::basis_functions(int span, double u, double* out) const {
    const int p = degree_;
    double left[kMaxBasis];
    double right[kMaxBasis];
    out[0] = 1.0;
    for (int j = 1; j <= p; ++j) {
        left[j] = u - knots_[span + 1 - j];
        right[j] = knots_[span + j] - u;
        double saved = 0.0;
        for (int r = 0; r < j; ++r) {
            const double temp = out[r] / (right[r + 1] + left[j - r]);
            out[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        out[j] = saved;
    }
}

void NurbsCurve::basis_function_derivatives(int span, double u, int order,
                                            double (*ders)[kMaxBasis]) const {
    const int p = degree_;
    const int n = std::min(order, p);  // derivatives above the degree vanish
    double ndu[kMaxBasis][kMaxBasis];  // basis values (upper triangle) and knot differences
    double left[kMaxBasis];
    double right[kMaxBasis];
    double a[2][kMaxBasis];

    ndu[0][0] = 1.0;
    for (int j = 1; j <= p; ++j) {
        left[j] = u - knots_[span + 1 - j];
        right[j] = knots_[span + j] - u;
        double saved = 0.0;
        for (int r = 0; r < j; ++r) {
            ndu[j][r] = right[r + 1] + left[j - r];
            const double temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    for (int j = 0; j <= p; ++j)
        ders[0][j] = ndu[j][p];

    for (int r = 0; r <= p; ++r) {
        int s1 = 0;
        int s2 = 1;
        a[0][0] = 1.0;
        for (int k = 1; k <= n; ++k) {
            double d = 0.0;
            const int rk = r - k;
            const int pk = p - k;
            if (r >= k) {
                a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
                d = a[s2][0] * ndu[rk][pk];
            }
            const int j1 = (rk >= -1) ? 1 : -rk;
            const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
            for (int j = j1; j <= j2; ++j) {
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
                d += a[s2][j] * ndu[rk + j][pk];
            }
            if (r <= pk) {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            std::swap(s1, s2);
        }
    }
    double factor = p;
    for (int k = 1; k <= n; ++k) {
        for (int j = 0; j <= p; ++j)
            ders[k][j] *= factor;
        factor *= (p - k);
    }
    for (int k = n + 1; k <= order; ++k) {
        for (int j = 0; j <= p; ++j)
            ders[k][j] = 0.0;
    }
}

Eigen::Vector3d NurbsCurve::point(double u) const {
    u = std::clamp(u, u_min(), u_max());
    const int span = find_span(u);
    double basis[kMaxBasis];
    basis_functions(span, u, basis);
    return point_from_basis(span, basis);
}

Eigen::Vector3d NurbsCurve::point_from_basis(int span, const double* basis) const {
    Eigen::Vector3d weighted_sum = Eigen::Vector3d::Zero();
    double weight_sum = 0.0;
    for (int j = 0; j <= degree_; ++j) {
        const int i = span - degree_ + j;
        const double nw = basis[j] * weights_[i];
        weighted_sum += nw * control_points_[i];
        weight_sum += nw;
    }
    return weighted_sum / weight_sum;
}

void NurbsCurve::derivatives(double u, int order, Eigen::Vector3d* out) const {
    u = std::clamp(u, u_min(), u_max());
    derivatives_in_span(find_span(u), u, order, out);
}

void NurbsCurve::derivatives_in_span(int span, double u, int order, Eigen::Vector3d* out) const {
    if (order < 0 || order > kMaxDerivativeOrder) {
        throw Error("NURBS derivative order " + std::to_string(order) + " is not supported (0.." +
                    std::to_string(kMaxDerivativeOrder) + ")");
    }
    double ders[kMaxDerivativeOrder + 1][kMaxBasis];
    basis_function_derivatives(span, u, order, ders);

    // Derivatives of the homogeneous curve (w*P, w), then A4.2's Leibniz-rule correction.
    Eigen::Vector3d weighted_ders[kMaxDerivativeOrder + 1];
    double weight_ders[kMaxDerivativeOrder + 1];
    for (int k = 0; k <= order; ++k) {
        weighted_ders[k].setZero();
        weight_ders[k] = 0.0;
        for (int j = 0; j <= degree_; ++j) {
            const int i = span - degree_ + j;
            const double nw = ders[k][j] * weights_[i];
            weighted_ders[k] += nw * control_points_[i];
            weight_ders[k] += nw;
        }
    }
    for (int k = 0; k <= order; ++k) {
        Eigen::Vector3d v = weighted_ders[k];
        for (int i = 1; i <= k; ++i)
            v -= kBinomial[k][i] * weight_ders[i] * out[k - i];
        out[k] = v / weight_ders[0];
    }
}

double NurbsCurve::gauss_legendre_length(int span, double a, double b) const {
    const double half = 0.5 * (b - a);
    const double mid = 0.5 * (a + b);
    Eigen::Vector3d d[2];
    double sum = 0.0;
    for (int g = 0; g < kGaussHalf; ++g) {
        const double offset = half * kGaussNodes[g];
        derivatives_in_span(span, mid - offset, 1, d);
        double speed = d[1].norm();
        derivatives_in_span(span, mid + offset, 1, d);
        speed += d[1].norm();
        sum += kGaussWeights[g] * speed;
    }
    return half * sum;
}

double NurbsCurve::adaptive_length(int span, double a, double b, double whole, int depth) const {
    const double mid = 0.5 * (a + b);
    const double left = gauss_legendre_length(span, a, mid);
    const double right = gauss_legendre_length(span, mid, b);
    const double refined = left + right;
    if (depth == 0 || !std::isfinite(refined) ||
        std::abs(refined - whole) <= kArcLengthTolerance * refined) {
        return refined;
    }
    return adaptive_length(span, a, mid, left, depth - 1) +
           adaptive_length(span, mid, b, right, depth - 1);
}

double NurbsCurve::arc_length(double u0, double u1) const {
    if (u0 > u1)
        std::swap(u0, u1);
    u0 = std::clamp(u0, u_min(), u_max());
    u1 = std::clamp(u1, u_min(), u_max());
    const int first = find_span(u0);
    const int last = find_span(u1);
    double length = 0.0;
    for (int span = first; span <= last; ++span) {
        const double a = std::max(u0, knots_[span]);
        const double b = std::min(u1, knots_[span + 1]);
        if (!(b > a))
            continue;  // empty span (repeated knot) or zero-length piece
        length +=
            adaptive_length(span, a, b, gauss_legendre_length(span, a, b), kArcLengthMaxDepth);
    }
    return length;
}

double NurbsCurve::greville_abscissa(int i) const {
    double sum = 0.0;
    for (int k = 1; k <= degree_; ++k)
        sum += knots_[i + k];
    return sum / degree_;
}

}  // namespace trajswarm
