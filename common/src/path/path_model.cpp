// Path model: control point layout, via constraints solved for the dependent control points, the
// decision vector and its bounds, and orientation interpolation along the path.
#include "trajswarm/path/path_model.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "trajswarm/core/error.hpp"

namespace trajswarm {

namespace {

// Quaternions shorter than this cannot be normalised meaningfully.
constexpr double kMinQuaternionNorm = 1e-9;

std::string pose_name(std::size_t index, std::size_t count) {
    std::string role = index == 0 ? "start" : (index + 1 == count ? "goal" : "via");
    return "pose " + std::to_string(index) + " (" + role + ")";
}

void validate_spec(const PathSpec& spec) {
    const std::size_t count = spec.imposed.size();
    if (count < 2) {
        throw Error("path needs at least 2 imposed poses (start and goal), got " +
                    std::to_string(count));
    }
    if (spec.degree < NurbsCurve::kMinDegree || spec.degree > NurbsCurve::kMaxDegree) {
        throw Error("path degree " + std::to_string(spec.degree) + " is out of range (allowed " +
                    std::to_string(NurbsCurve::kMinDegree) + ".." +
                    std::to_string(NurbsCurve::kMaxDegree) + ")");
    }
    for (std::size_t i = 0; i < count; ++i) {
        const Pose& pose = spec.imposed[i];
        if (!pose.position.allFinite()) {
            throw Error("path " + pose_name(i, count) + " has a non-finite position");
        }
        if (!pose.orientation.coeffs().allFinite()) {
            throw Error("path " + pose_name(i, count) + " has a non-finite orientation quaternion");
        }
        if (pose.orientation.norm() < kMinQuaternionNorm) {
            throw Error("path " + pose_name(i, count) + " has a zero-norm orientation quaternion");
        }
    }
    if (!spec.workspace_min.allFinite() || !spec.workspace_max.allFinite()) {
        throw Error("path workspace_min and workspace_max must be set to finite values");
    }
    for (int axis = 0; axis < 3; ++axis) {
        if (spec.workspace_min[axis] > spec.workspace_max[axis]) {
            throw Error("path workspace_min exceeds workspace_max on axis " + std::to_string(axis) +
                        " (" + std::to_string(spec.workspace_min[axis]) + " > " +
                        std::to_string(spec.workspace_max[axis]) + ")");
        }
    }
    if (!(std::isfinite(spec.weight_min) && std::isfinite(spec.weight_max) &&
          spec.weight_min > 0.0 && spec.weight_min <= spec.weight_max)) {
        throw Error("path weight range [" + std::to_string(spec.weight_min) + ", " +
                    std::to_string(spec.weight_max) +
                    "] is invalid: need 0 < weight_min <= weight_max, both finite");
    }
    const int n_vias = static_cast<int>(count) - 2;
    const int required = PathModel::required_free_control_points(n_vias, spec.degree);
    if (spec.free_control_points < required) {
        throw Error("path with " + std::to_string(n_vias) + " via pose(s) and degree " +
                    std::to_string(spec.degree) + " needs at least " + std::to_string(required) +
                    " free control points, got " + std::to_string(spec.free_control_points));
    }
}

// Free control points per segment (start->via1, ..., viaN->goal): the minimum each segment needs,
// then the rest one by one to the segment with the most chord length per control point, so the
// via parameters roughly follow the chord-length distribution.
std::vector<int> free_points_per_segment(const PathSpec& spec) {
    const int n_segments = static_cast<int>(spec.imposed.size()) - 1;
    const int p = spec.degree;
    std::vector<int> counts(static_cast<std::size_t>(n_segments), 0);
    if (n_segments > 1) {
        for (int s = 0; s < n_segments; ++s) {
            counts[s] = (s == 0 || s == n_segments - 1) ? 1 : p;
        }
    }
    std::vector<double> chords(static_cast<std::size_t>(n_segments));
    for (int s = 0; s < n_segments; ++s) {
        chords[s] = (spec.imposed[s + 1].position - spec.imposed[s].position).norm();
    }
    if (std::accumulate(chords.begin(), chords.end(), 0.0) <= 0.0) {
        std::fill(chords.begin(), chords.end(), 1.0);
    }
    int extra = spec.free_control_points - std::accumulate(counts.begin(), counts.end(), 0);
    for (; extra > 0; --extra) {
        int best = 0;
        for (int s = 1; s < n_segments; ++s) {
            if (chords[s] / (counts[s] + 1) > chords[best] / (counts[best] + 1))
                best = s;
        }
        ++counts[best];
    }
    return counts;
}

}  // namespace

int PathModel::required_free_control_points(int n_vias, int degree) {
    const int separation = n_vias >= 1 ? (n_vias - 1) * degree + 2 : 0;
    const int enough_for_degree = degree - 1 - n_vias;  // n_control_points >= degree + 1
    return std::max({0, separation, enough_for_degree});
}

PathModel::PathModel(PathSpec spec) : spec_(std::move(spec)) {
    validate_spec(spec_);
    for (Pose& pose : spec_.imposed)
        pose.orientation.normalize();

    const int p = spec_.degree;
    const int n_vias = num_vias();
    const int n_free = spec_.free_control_points;
    n_control_points_ = 2 + n_vias + n_free;
    knots_ = NurbsCurve::clamped_uniform_knots(n_control_points_, p);

    // Index layout: start, free..., dependent 1, free..., dependent N, free..., goal.
    const std::vector<int> per_segment = free_points_per_segment(spec_);
    int index = 1;
    for (std::size_t s = 0; s < per_segment.size(); ++s) {
        for (int k = 0; k < per_segment[s]; ++k)
            free_indices_.push_back(index++);
        if (s + 1 < per_segment.size())
            dependent_indices_.push_back(index++);
    }

    // A throwaway curve gives the Greville abscissae and the basis values at the via parameters.
    const NurbsCurve layout(
        p, knots_, std::vector<Eigen::Vector3d>(n_control_points_, Eigen::Vector3d::Zero()),
        std::vector<double>(n_control_points_, 1.0));
    imposed_parameters_.push_back(0.0);
    for (int v = 0; v < n_vias; ++v) {
        ViaConstraint via;
        via.dependent_index = dependent_indices_[v];
        const double u = layout.greville_abscissa(via.dependent_index);
        via.span = layout.find_span(u);
        via.basis.fill(0.0);
        layout.basis_functions(via.span, u, via.basis.data());
        via.position = spec_.imposed[v + 1].position;
        if (!(via.basis[via.dependent_index - (via.span - p)] > 0.0)) {
            throw Error("path layout error: dependent control point " +
                        std::to_string(via.dependent_index) + " has no influence at its via");
        }
        vias_.push_back(via);
        imposed_parameters_.push_back(u);
    }
    imposed_parameters_.push_back(1.0);

    build_orientation_spline();

    const int n_interior = n_control_points_ - 2;
    const int dim = 3 * n_free + n_interior;
    lower_bounds_.resize(dim);
    upper_bounds_.resize(dim);
    initial_guess_.resize(dim);
    for (int k = 0; k < n_free; ++k) {
        lower_bounds_.segment<3>(3 * k) = spec_.workspace_min;
        upper_bounds_.segment<3>(3 * k) = spec_.workspace_max;
        // Polyline point at the Greville abscissa, linear in the parameter within a segment.
        const double g = layout.greville_abscissa(free_indices_[k]);
        const auto after =
            std::upper_bound(imposed_parameters_.begin() + 1, imposed_parameters_.end() - 1, g);
        const std::size_t s = static_cast<std::size_t>(after - imposed_parameters_.begin()) - 1;
        const double t =
            (g - imposed_parameters_[s]) / (imposed_parameters_[s + 1] - imposed_parameters_[s]);
        const Eigen::Vector3d on_polyline =
            (1.0 - t) * spec_.imposed[s].position + t * spec_.imposed[s + 1].position;
        initial_guess_.segment<3>(3 * k) =
            on_polyline.cwiseMax(spec_.workspace_min).cwiseMin(spec_.workspace_max);
    }
    const double unit_weight = std::clamp(1.0, spec_.weight_min, spec_.weight_max);
    for (int i = 0; i < n_interior; ++i) {
        lower_bounds_[3 * n_free + i] = spec_.weight_min;
        upper_bounds_[3 * n_free + i] = spec_.weight_max;
        initial_guess_[3 * n_free + i] = unit_weight;
    }
}

NurbsCurve PathModel::make_curve() const {
    std::vector<Eigen::Vector3d> points(n_control_points_, Eigen::Vector3d::Zero());
    points.front() = spec_.imposed.front().position;
    points.back() = spec_.imposed.back().position;
    NurbsCurve curve(spec_.degree, knots_, std::move(points),
                     std::vector<double>(n_control_points_, 1.0));
    build(initial_guess_.data(), curve);
    return curve;
}

void PathModel::build(const double* x, NurbsCurve& curve) const {
    if (curve.num_control_points() != n_control_points_ || curve.degree() != spec_.degree) {
        throw Error("PathModel::build: curve was not made by this model's make_curve()");
    }
    const int p = spec_.degree;
    const int n_free = static_cast<int>(free_indices_.size());
    const int last = n_control_points_ - 1;

    curve.control_point(0) = spec_.imposed.front().position;
    curve.control_point(last) = spec_.imposed.back().position;
    curve.set_weight(0, 1.0);
    curve.set_weight(last, 1.0);
    for (int k = 0; k < n_free; ++k) {
        curve.control_point(free_indices_[k]) =
            Eigen::Vector3d(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
    }
    const double* weights = x + 3 * n_free;
    for (int i = 1; i < last; ++i)
        curve.set_weight(i, weights[i - 1]);

    // sum_i N_i w_i (P_i - V) = 0, solved for the dependent point; no other dependent point is in
    // the span by construction of the layout.
    for (const ViaConstraint& via : vias_) {
        Eigen::Vector3d weighted_offset = Eigen::Vector3d::Zero();
        double dependent_coefficient = 0.0;
        for (int j = 0; j <= p; ++j) {
            const int i = via.span - p + j;
            const double coefficient = via.basis[j] * curve.weight(i);
            if (i == via.dependent_index) {
                dependent_coefficient = coefficient;
            } else {
                weighted_offset += coefficient * (curve.control_point(i) - via.position);
            }
        }
        curve.control_point(via.dependent_index) =
            via.position - weighted_offset / dependent_coefficient;
    }
}

void PathModel::build(const Eigen::VectorXd& x, NurbsCurve& curve) const {
    if (x.size() != dimension()) {
        throw Error("path decision vector has " + std::to_string(x.size()) + " entries, expected " +
                    std::to_string(dimension()));
    }
    const int weights_start = 3 * static_cast<int>(free_indices_.size());
    for (int k = 0; k < x.size(); ++k) {
        if (!std::isfinite(x[k])) {
            throw Error("path decision vector entry " + std::to_string(k) + " is not finite");
        }
        if (k >= weights_start && !(x[k] > 0.0)) {
            throw Error("path decision vector entry " + std::to_string(k) +
                        " (weight of control point " + std::to_string(k - weights_start + 1) +
                        ") must be positive");
        }
    }
    build(x.data(), curve);
}

void PathModel::build_orientation_spline() {
    const std::size_t n = spec_.imposed.size();
    orientation_keys_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        orientation_keys_[i] = spec_.imposed[i].orientation.coeffs();
        if (i > 0 && orientation_keys_[i].dot(orientation_keys_[i - 1]) < 0.0)
            orientation_keys_[i] = -orientation_keys_[i];  // the shorter way round
    }
    // Natural cubic spline: h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = r_i for the
    // interior keys, M_0 = M_{n-1} = 0; tridiagonal, solved by the Thomas algorithm.
    orientation_curvatures_.assign(n, Eigen::Vector4d::Zero());
    if (n < 3)
        return;
    const std::vector<double>& u = imposed_parameters_;
    std::vector<double> diagonal(n, 0.0), upper(n, 0.0);
    std::vector<Eigen::Vector4d> rhs(n, Eigen::Vector4d::Zero());
    for (std::size_t i = 1; i + 1 < n; ++i) {
        const double h0 = u[i] - u[i - 1], h1 = u[i + 1] - u[i];
        diagonal[i] = 2.0 * (h0 + h1);
        upper[i] = h1;
        rhs[i] = 6.0 * ((orientation_keys_[i + 1] - orientation_keys_[i]) / h1 -
                        (orientation_keys_[i] - orientation_keys_[i - 1]) / h0);
        if (i > 1) {
            const double lower = h0;  // coefficient of M_{i-1}
            const double factor = lower / diagonal[i - 1];
            diagonal[i] -= factor * upper[i - 1];
            rhs[i] -= factor * rhs[i - 1];
        }
    }
    for (std::size_t i = n - 2; i >= 1; --i) {
        orientation_curvatures_[i] =
            (rhs[i] - upper[i] * orientation_curvatures_[i + 1]) / diagonal[i];
    }
}

Eigen::Quaterniond PathModel::orientation_at(double u) const {
    u = std::clamp(u, imposed_parameters_.front(), imposed_parameters_.back());
    const auto after =
        std::upper_bound(imposed_parameters_.begin() + 1, imposed_parameters_.end() - 1, u);
    const std::size_t s = static_cast<std::size_t>(after - imposed_parameters_.begin()) - 1;
    const double h = imposed_parameters_[s + 1] - imposed_parameters_[s];
    const double t = (u - imposed_parameters_[s]) / h;
    const Eigen::Vector4d& q0 = orientation_keys_[s];
    const Eigen::Vector4d& q1 = orientation_keys_[s + 1];
    Eigen::Vector4d q;
    if (orientation_keys_.size() == 2) {
        // Start to goal only: constant angular speed (SLERP).
        const double theta = 2.0 * std::atan2((q0 - q1).norm(), (q0 + q1).norm());
        if (theta < 1e-8) {
            q = (1.0 - t) * q0 + t * q1;  // slerp == lerp to O(theta^3)
        } else {
            const double sin_theta = std::sin(theta);
            q = (std::sin((1.0 - t) * theta) / sin_theta) * q0 +
                (std::sin(t * theta) / sin_theta) * q1;
        }
    } else {
        const double a = 1.0 - t, b = t;
        q = a * q0 + b * q1 +
            ((a * a * a - a) * orientation_curvatures_[s] +
             (b * b * b - b) * orientation_curvatures_[s + 1]) *
                (h * h / 6.0);
    }
    q.normalize();
    return Eigen::Quaterniond(q[3], q[0], q[1], q[2]);  // coeffs() order is (x, y, z, w)
}

}  // namespace trajswarm
