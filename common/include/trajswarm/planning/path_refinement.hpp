#pragma once
// Exact refinement of a coarse path into a richer one by knot insertion (The NURBS Book, Piegl &
// Tiller, section 5.2: Boehm's algorithm on the homogeneous control points, which keeps the
// curve's shape exactly). Used by the coarse-to-fine planner (coarse_to_fine.hpp): optimise few
// control points, then continue in the richer decision vector from the same curve.
//
// Two layouts nest when the fine knot vector contains the coarse one and every via sits at the
// same curve parameter in both (so the via constraints and the tool orientation along the path,
// which follows the imposed parameters, agree too). With uniform knots that means
// (n_fine - degree) a multiple of (n_coarse - degree), n = control points, and the vias' Greville
// abscissae equal: e.g. one via at degree 3 with 8, 16 and 32 free control points (the shipped
// scenarios' layout). nested_coarse_layout finds such a coarse layout.
#include <vector>

#include "trajswarm/path/nurbs.hpp"
#include "trajswarm/path/path_model.hpp"

namespace trajswarm {

// True when `coarse` refines exactly into `fine` (same poses, degree, workspace and weight range;
// knots nested; via parameters equal to 1e-12).
bool layouts_nest(const PathSpec& coarse, const PathSpec& fine);

// The largest free_control_points in [required, at_most], below fine.free_control_points, whose
// layout nests into `fine`'s; 0 if there is none.
int nested_coarse_layout(const PathSpec& fine, int at_most);

class PathRefinement {
  public:
    // Throws Error unless layouts_nest(coarse.spec(), fine.spec()).
    PathRefinement(const PathModel& coarse, const PathModel& fine);

    // The fine decision vector of the coarse curve x_coarse describes: the refined free control
    // points and interior weights, each clamped into the fine bounds (a refined control point is
    // a convex combination of coarse ones, the solved via points included, and only those can lie
    // outside the workspace box: then the curve is no longer exactly the coarse one). Writes
    // fine.dimension() values. No allocation.
    void refine(const double* x_coarse, double* x_fine);

    const PathModel& coarse() const { return coarse_; }
    const PathModel& fine() const { return fine_; }

  private:
    const PathModel& coarse_;
    const PathModel& fine_;
    NurbsCurve coarse_curve_;  // workspace of refine()
    // Homogeneous fine control point j = sum_i insertion_[j][i] (w_i P_i, w_i) of the coarse ones.
    std::vector<std::vector<double>> insertion_;
};

}  // namespace trajswarm
