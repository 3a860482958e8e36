#pragma once
// The tool path the optimisers search over: one clamped NURBS from the start pose through the via
// poses to the goal pose, parametrised by a flat decision vector x. Endpoints are fixed; for each
// via one control point is dependent, solved from the others so that the curve passes exactly
// through the via position at a fixed parameter. A single curve with simple interior knots is
// C^(degree-1) everywhere, so the path is C2 at the vias for degree >= 3.
//
// Decision vector layout (dimension() = 3 * free_control_points + n_interior):
//   x[3k .. 3k+2]            coordinates of control point free_indices()[k]
//   x[3F + (i - 1)]          weight of interior control point i, i in [1, n_control_points - 2]
//                            (free and dependent points alike; F = free_control_points)
// A PathModel is immutable after construction; its const methods may be called from several
// threads, each with its own NurbsCurve from make_curve().
#include <array>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "trajswarm/path/nurbs.hpp"
#include "trajswarm/spatial/pose.hpp"

namespace trajswarm {

struct PathSpec {
    std::vector<Pose> imposed;  // start, vias..., goal; at least 2
    int degree = 3;
    int free_control_points = 0;  // see PathModel::required_free_control_points
    // Box for the free control point coordinates (metres); must be set, the NaN default is
    // rejected. Imposed positions are not required to lie inside it.
    Eigen::Vector3d workspace_min =
        Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    Eigen::Vector3d workspace_max =
        Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    double weight_min = 0.5;
    double weight_max = 2.0;
};

class PathModel {
  public:
    // Validates the spec (throws Error naming the problem) and lays out the control points.
    explicit PathModel(PathSpec spec);

    // Smallest free_control_points accepted for n_vias vias at this degree: one free point before
    // the first and after the last via, degree free points between consecutive vias (so the via
    // equations do not share control points), and at least degree + 1 control points in total.
    static int required_free_control_points(int n_vias, int degree);

    const PathSpec& spec() const { return spec_; }  // orientations normalised
    int degree() const { return spec_.degree; }
    int num_vias() const { return static_cast<int>(spec_.imposed.size()) - 2; }
    int num_control_points() const { return n_control_points_; }
    // Control point indices driven by x, and those solved for the vias (one per via, in order).
    const std::vector<int>& free_indices() const { return free_indices_; }
    const std::vector<int>& dependent_indices() const { return dependent_indices_; }

    int dimension() const { return static_cast<int>(lower_bounds_.size()); }
    const Eigen::VectorXd& lower_bounds() const { return lower_bounds_; }
    const Eigen::VectorXd& upper_bounds() const { return upper_bounds_; }
    // Control points on the polyline through the imposed positions (mapped by Greville abscissa,
    // piecewise linearly between the imposed parameters), weights 1, clamped into the bounds.
    Eigen::VectorXd initial_guess() const { return initial_guess_; }
    // Curve parameter of each imposed pose: 0, the via parameters (increasing), 1.
    const std::vector<double>& imposed_parameters() const { return imposed_parameters_; }

    // A curve of the right shape, filled with the initial guess. Allocates; call once per worker.
    NurbsCurve make_curve() const;
    // Hot path: fills curve (from make_curve) for x (dimension() entries) without allocating.
    // Every control point and weight is overwritten, so the result depends on x only. Weights in
    // x must be positive (set_weight throws otherwise); coordinates outside the box are accepted.
    void build(const double* x, NurbsCurve& curve) const;
    // Checked entry point: throws Error on a wrong length, non-finite or non-positive-weight x.
    void build(const Eigen::VectorXd& x, NurbsCurve& curve) const;

    // Tool orientation at curve parameter u (clamped to [0, 1]). With only start and goal: the
    // shortest-arc SLERP. With vias: a natural cubic spline through the imposed quaternions (signs
    // aligned, knots at the imposed parameters) in R^4, normalised: exact at every imposed pose,
    // C2 in u, so the tool's angular velocity is continuous through the vias (a SLERP per segment
    // has a corner there and the timing must nearly stop the tool). Unit norm; no allocation.
    Eigen::Quaterniond orientation_at(double u) const;

  private:
    void build_orientation_spline();

    // Coefficients of one via equation sum_i N_i(u_v) w_i (P_i - V) = 0, precomputed because the
    // basis values depend on the knots only.
    struct ViaConstraint {
        int dependent_index;
        int span;
        std::array<double, NurbsCurve::kMaxDegree + 1> basis;  // N_{span-degree+j}(u_v)
        Eigen::Vector3d position;
    };

    PathSpec spec_;
    int n_control_points_ = 0;
    std::vector<double> knots_;
    std::vector<int> free_indices_;
    std::vector<int> dependent_indices_;
    std::vector<double> imposed_parameters_;
    std::vector<ViaConstraint> vias_;
    // Orientation spline: sign-aligned imposed quaternions (x, y, z, w) and the spline's second
    // derivatives at the imposed parameters (zero at both ends: a natural spline).
    std::vector<Eigen::Vector4d> orientation_keys_, orientation_curvatures_;
    Eigen::VectorXd lower_bounds_;
    Eigen::VectorXd upper_bounds_;
    Eigen::VectorXd initial_guess_;
};

}  // namespace trajswarm
