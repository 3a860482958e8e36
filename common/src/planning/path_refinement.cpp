#include "trajswarm/planning/path_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "trajswarm/core/error.hpp"

namespace trajswarm {
namespace {

constexpr double kKnotTolerance = 1e-12;

bool same_poses(const PathSpec& a, const PathSpec& b) {
    if (a.imposed.size() != b.imposed.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.imposed.size(); ++i) {
        if (a.imposed[i].position != b.imposed[i].position ||
            a.imposed[i].orientation.coeffs() != b.imposed[i].orientation.coeffs()) {
            return false;
        }
    }
    return true;
}

// Every coarse knot (with its multiplicity) is a fine knot, both sorted.
bool knots_contained(const std::vector<double>& coarse, const std::vector<double>& fine) {
    std::size_t f = 0;
    for (double knot : coarse) {
        while (f < fine.size() && fine[f] < knot - kKnotTolerance) {
            ++f;
        }
        if (f == fine.size() || std::abs(fine[f] - knot) > kKnotTolerance) {
            return false;
        }
        ++f;
    }
    return true;
}

// Boehm's single knot insertion on the rows of `rows` (each a fine control point as a combination
// of the coarse ones): u goes into span k, knots[k] <= u < knots[k+1] (The NURBS Book, A5.1).
void insert_knot(double u, int degree, std::vector<double>& knots,
                 std::vector<std::vector<double>>& rows) {
    const int k =
        static_cast<int>(std::upper_bound(knots.begin(), knots.end(), u) - knots.begin()) - 1;
    std::vector<std::vector<double>> out(rows.size() + 1);
    for (int i = 0; i <= static_cast<int>(rows.size()); ++i) {
        if (i <= k - degree) {
            out[i] = rows[i];
        } else if (i >= k + 1) {
            out[i] = rows[i - 1];
        } else {
            const double alpha = (u - knots[i]) / (knots[i + degree] - knots[i]);
            out[i].resize(rows[i].size());
            for (std::size_t c = 0; c < rows[i].size(); ++c) {
                out[i][c] = alpha * rows[i][c] + (1.0 - alpha) * rows[i - 1][c];
            }
        }
    }
    knots.insert(knots.begin() + k + 1, u);
    rows = std::move(out);
}

}  // namespace

bool layouts_nest(const PathSpec& coarse, const PathSpec& fine) {
    if (coarse.degree != fine.degree || !same_poses(coarse, fine) ||
        coarse.workspace_min != fine.workspace_min || coarse.workspace_max != fine.workspace_max ||
        coarse.weight_min != fine.weight_min || coarse.weight_max != fine.weight_max ||
        coarse.free_control_points >= fine.free_control_points) {
        return false;
    }
    try {
        const PathModel c(coarse);
        const PathModel f(fine);
        const std::vector<double>& cu = c.imposed_parameters();
        const std::vector<double>& fu = f.imposed_parameters();
        for (std::size_t i = 0; i < cu.size(); ++i) {
            if (std::abs(cu[i] - fu[i]) > kKnotTolerance) {
                return false;
            }
        }
        return knots_contained(c.make_curve().knots(), f.make_curve().knots());
    } catch (const Error&) {
        return false;  // e.g. too few free control points for the vias
    }
}

int nested_coarse_layout(const PathSpec& fine, int at_most) {
    const int required = PathModel::required_free_control_points(
        static_cast<int>(fine.imposed.size()) - 2, fine.degree);
    for (int points = std::min(at_most, fine.free_control_points - 1);
         points >= std::max(1, required); --points) {
        PathSpec coarse = fine;
        coarse.free_control_points = points;
        if (layouts_nest(coarse, fine)) {
            return points;
        }
    }
    return 0;
}

PathRefinement::PathRefinement(const PathModel& coarse, const PathModel& fine)
    : coarse_(coarse), fine_(fine), coarse_curve_(coarse.make_curve()) {
    if (!layouts_nest(coarse.spec(), fine.spec())) {
        throw Error("path refinement: a path of " +
                    std::to_string(coarse.spec().free_control_points) +
                    " free control points does not refine exactly into one of " +
                    std::to_string(fine.spec().free_control_points));
    }
    const int n = coarse.num_control_points();
    insertion_.assign(static_cast<std::size_t>(n), std::vector<double>(n, 0.0));
    for (int i = 0; i < n; ++i) {
        insertion_[i][i] = 1.0;
    }
    std::vector<double> knots = coarse_curve_.knots();
    const std::vector<double> target = fine.make_curve().knots();
    const auto count_near = [](const std::vector<double>& in, double knot) {
        return std::count_if(in.begin(), in.end(),
                             [&](double k) { return std::abs(k - knot) <= kKnotTolerance; });
    };
    for (double knot : target) {  // each fine knot the coarse vector lacks, once per lack
        if (count_near(knots, knot) < count_near(target, knot)) {
            insert_knot(knot, coarse.degree(), knots, insertion_);
        }
    }
    if (static_cast<int>(insertion_.size()) != fine.num_control_points()) {
        throw Error("path refinement: knot insertion gave " + std::to_string(insertion_.size()) +
                    " control points, the fine path has " +
                    std::to_string(fine.num_control_points()));
    }
}

void PathRefinement::refine(const double* x_coarse, double* x_fine) {
    coarse_.build(x_coarse, coarse_curve_);
    const Eigen::VectorXd& lower = fine_.lower_bounds();
    const Eigen::VectorXd& upper = fine_.upper_bounds();
    const int n_coarse = coarse_curve_.num_control_points();
    const auto homogeneous = [&](int j) {
        Eigen::Vector4d q = Eigen::Vector4d::Zero();
        for (int i = 0; i < n_coarse; ++i) {
            const double a = insertion_[j][i];
            if (a != 0.0) {
                const double w = coarse_curve_.weight(i);
                q.head<3>() += a * w * coarse_curve_.control_point(i);
                q[3] += a * w;
            }
        }
        return q;
    };
    const std::vector<int>& free = fine_.free_indices();
    const int n_free = static_cast<int>(free.size());
    for (int k = 0; k < n_free; ++k) {
        const Eigen::Vector4d q = homogeneous(free[k]);
        for (int d = 0; d < 3; ++d) {
            const int at = 3 * k + d;
            x_fine[at] = std::clamp(q[d] / q[3], lower[at], upper[at]);
        }
    }
    const int last = fine_.num_control_points() - 1;
    for (int j = 1; j < last; ++j) {
        const int at = 3 * n_free + j - 1;
        x_fine[at] = std::clamp(homogeneous(j)[3], lower[at], upper[at]);
    }
}

}  // namespace trajswarm
