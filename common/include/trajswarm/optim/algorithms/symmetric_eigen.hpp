#pragma once
// Eigendecomposition of a real symmetric matrix into preallocated storage, for CMA-ES's
// covariance matrix (cma_es.hpp): Householder reduction to tridiagonal form, then the implicit QL
// algorithm with Wilkinson-type shifts (the classic EISPACK tred2/tql2 pair; J. H. Wilkinson,
// C. Reinsch, "Handbook for Automatic Computation, Vol. II: Linear Algebra", 1971).
//
// Why not Eigen::SelfAdjointEigenSolver: its compute() allocates a workspace every call (the
// Householder sequence is evaluated through a temporary), and the engines allocate nothing in
// their steady-state ask/tell (tests/unit/test_optimizer_allocations.cpp). This one uses only
// + - * / and sqrt (no libm hypot), so results reproduce bit for bit for the same build.
#include <Eigen/Core>

namespace trajswarm {

class SymmetricEigen {
  public:
    // Storage for n x n matrices; compute() on that size then allocates nothing.
    explicit SymmetricEigen(Eigen::Index n = 0);
    void resize(Eigen::Index n);

    // Decomposes the symmetric `matrix` (only read, the lower triangle and diagonal are used):
    // matrix = vectors() * diag(values()) * vectors()^T, values ascending, vectors orthonormal
    // columns. Returns false when the input is not finite or the QL iteration does not converge
    // (then values() and vectors() are unspecified).
    bool compute(const Eigen::MatrixXd& matrix);

    const Eigen::VectorXd& values() const { return values_; }
    const Eigen::MatrixXd& vectors() const { return vectors_; }

  private:
    void tridiagonalize();
    bool diagonalize();

    Eigen::MatrixXd vectors_;
    Eigen::VectorXd values_;
    Eigen::VectorXd off_diagonal_;
};

}  // namespace trajswarm
