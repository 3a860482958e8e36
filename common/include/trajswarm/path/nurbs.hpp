#pragma once
// A clamped 3D NURBS curve (The NURBS Book, Piegl & Tiller): span search (A2.1), basis functions
// and their derivatives (A2.2/A2.3), rational derivatives (A4.2) and Gauss-Legendre arc length.
// Evaluation never allocates: basis values live in fixed-size stack arrays sized for kMaxDegree,
// so one curve object can be re-filled and evaluated per candidate in the optimiser hot path.
#include <vector>

#include <Eigen/Core>

namespace trajswarm {

class NurbsCurve {
  public:
    static constexpr int kMinDegree = 2;
    static constexpr int kMaxDegree = 7;
    static constexpr int kMaxDerivativeOrder = 3;

    // Validates everything and throws Error naming the problem: degree in [kMinDegree,
    // kMaxDegree], knots.size() == control_points.size() + degree + 1, knots finite and
    // non-decreasing, clamped (first and last degree+1 knots equal, no knot of multiplicity above
    // degree elsewhere), weights.size() == control_points.size(), weights positive and finite,
    // control points finite.
    NurbsCurve(int degree, std::vector<double> knots, std::vector<Eigen::Vector3d> control_points,
               std::vector<double> weights);

    // Clamped knots with equally spaced interior knots on [0, 1]; needs n_control_points >=
    // degree + 1.
    static std::vector<double> clamped_uniform_knots(int n_control_points, int degree);

    int degree() const { return degree_; }
    int num_control_points() const { return static_cast<int>(control_points_.size()); }
    const std::vector<double>& knots() const { return knots_; }
    const std::vector<Eigen::Vector3d>& control_points() const { return control_points_; }
    const std::vector<double>& weights() const { return weights_; }
    double u_min() const { return knots_[degree_]; }
    double u_max() const { return knots_[control_points_.size()]; }

    // In-place mutators for re-filling a curve without reallocation. Indices are not checked
    // (hot path); the caller keeps points finite. set_weight throws Error for w <= 0 or non-finite
    // because such a weight makes every evaluation meaningless.
    const Eigen::Vector3d& control_point(int i) const { return control_points_[i]; }
    Eigen::Vector3d& control_point(int i) { return control_points_[i]; }
    double weight(int i) const { return weights_[i]; }
    void set_weight(int i, double w);

    // Knot span index s with knots[s] <= u < knots[s+1], s in [degree, n-1]; u at or beyond the
    // domain end maps to the last non-empty span, u below the start to the first.
    int find_span(double u) const;
    // The degree+1 non-zero basis functions N_{span-degree..span}(u) into out[0..degree].
    void basis_functions(int span, double u, double* out) const;
    // ders[k][j] = k-th derivative of N_{span-degree+j} at u for k in [0, order], order in
    // [0, kMaxDerivativeOrder]; derivatives above the degree are zero.
    void basis_function_derivatives(int span, double u, int order,
                                    double (*ders)[kMaxDegree + 1]) const;

    // Curve point; u is clamped to [u_min(), u_max()].
    Eigen::Vector3d point(double u) const;
    // The same from find_span(u) and basis_functions(span, u) computed by the caller (they depend
    // on the knots only: the cost computes them once per sample parameter); bit-identical.
    Eigen::Vector3d point_from_basis(int span, const double* basis) const;
    // out[k] = k-th derivative of the curve at u for k in [0, order], order in [0, 3]; u is
    // clamped to the domain. At an interior knot the right-hand span is used.
    void derivatives(double u, int order, Eigen::Vector3d* out) const;
    // Same, with the knot span chosen by the caller (u must lie in [knots[span], knots[span+1]]):
    // lets a caller take one-sided derivatives at a knot.
    void derivatives_in_span(int span, double u, int order, Eigen::Vector3d* out) const;

    // Length of the curve between u0 and u1 (order irrelevant, both clamped to the domain).
    // 16-point Gauss-Legendre per knot span, compared with the rule on the two halves of the span
    // and bisected (on the stack, depth <= 12) until they agree to 1e-12 relative: smooth spans
    // cost 48 evaluations, sharply weighted ones (strongly uneven weights) get refined.
    double arc_length() const { return arc_length(u_min(), u_max()); }
    double arc_length(double u0, double u1) const;

    // (knots[i+1] + ... + knots[i+degree]) / degree: where control point i acts most.
    double greville_abscissa(int i) const;

  private:
    double gauss_legendre_length(int span, double a, double b) const;
    double adaptive_length(int span, double a, double b, double whole, int depth) const;

    int degree_;
    std::vector<double> knots_;
    std::vector<Eigen::Vector3d> control_points_;
    std::vector<double> weights_;
};

}  // namespace trajswarm
