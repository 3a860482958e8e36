#include "trajswarm/optim/algorithms/symmetric_eigen.hpp"

#include <cmath>
#include <limits>

namespace trajswarm {
namespace {

// sqrt(a^2 + b^2) without overflow, from basic operations only (libm's hypot may differ in the
// last bit between C libraries).
double hypotenuse(double a, double b) {
    const double x = std::fabs(a);
    const double y = std::fabs(b);
    const double big = x > y ? x : y;
    const double small = x > y ? y : x;
    if (big == 0.0) {
        return 0.0;
    }
    const double ratio = small / big;
    return big * std::sqrt(1.0 + ratio * ratio);
}

constexpr int kMaxQlIterations = 64;  // per eigenvalue; about 2 are usual

}  // namespace

SymmetricEigen::SymmetricEigen(Eigen::Index n) {
    resize(n);
}

void SymmetricEigen::resize(Eigen::Index n) {
    vectors_.resize(n, n);
    values_.resize(n);
    off_diagonal_.resize(n);
}

bool SymmetricEigen::compute(const Eigen::MatrixXd& matrix) {
    const Eigen::Index n = matrix.rows();
    if (vectors_.rows() != n) {
        resize(n);
    }
    for (Eigen::Index j = 0; j < n; ++j) {
        for (Eigen::Index i = j; i < n; ++i) {
            const double value = matrix(i, j);
            if (!std::isfinite(value)) {
                return false;
            }
            vectors_(i, j) = value;
            vectors_(j, i) = value;
        }
    }
    if (n == 0) {
        return true;
    }
    tridiagonalize();
    return diagonalize();
}

// Householder reduction of vectors_ (holding the matrix) to tridiagonal form: diagonal in
// values_, sub-diagonal in off_diagonal_[1..n-1]; vectors_ ends holding the accumulated
// orthogonal transformation.
void SymmetricEigen::tridiagonalize() {
    Eigen::MatrixXd& v = vectors_;
    Eigen::VectorXd& d = values_;
    Eigen::VectorXd& e = off_diagonal_;
    const Eigen::Index n = v.rows();
    for (Eigen::Index j = 0; j < n; ++j) {
        d(j) = v(n - 1, j);
    }
    for (Eigen::Index i = n - 1; i > 0; --i) {
        // Scale row i to avoid under- and overflow.
        double scale = 0.0;
        double h = 0.0;
        for (Eigen::Index k = 0; k < i; ++k) {
            scale += std::fabs(d(k));
        }
        if (scale == 0.0) {
            e(i) = d(i - 1);
            for (Eigen::Index j = 0; j < i; ++j) {
                d(j) = v(i - 1, j);
                v(i, j) = 0.0;
                v(j, i) = 0.0;
            }
        } else {
            // The Householder vector.
            for (Eigen::Index k = 0; k < i; ++k) {
                d(k) /= scale;
                h += d(k) * d(k);
            }
            double f = d(i - 1);
            double g = std::sqrt(h);
            if (f > 0.0) {
                g = -g;
            }
            e(i) = scale * g;
            h -= f * g;
            d(i - 1) = f - g;
            for (Eigen::Index j = 0; j < i; ++j) {
                e(j) = 0.0;
            }
            // Apply the similarity transformation to the remaining columns.
            for (Eigen::Index j = 0; j < i; ++j) {
                f = d(j);
                v(j, i) = f;
                g = e(j) + v(j, j) * f;
                for (Eigen::Index k = j + 1; k <= i - 1; ++k) {
                    g += v(k, j) * d(k);
                    e(k) += v(k, j) * f;
                }
                e(j) = g;
            }
            f = 0.0;
            for (Eigen::Index j = 0; j < i; ++j) {
                e(j) /= h;
                f += e(j) * d(j);
            }
            const double hh = f / (h + h);
            for (Eigen::Index j = 0; j < i; ++j) {
                e(j) -= hh * d(j);
            }
            for (Eigen::Index j = 0; j < i; ++j) {
                f = d(j);
                g = e(j);
                for (Eigen::Index k = j; k <= i - 1; ++k) {
                    v(k, j) -= f * e(k) + g * d(k);
                }
                d(j) = v(i - 1, j);
                v(i, j) = 0.0;
            }
        }
        d(i) = h;
    }
    // Accumulate the transformations.
    for (Eigen::Index i = 0; i < n - 1; ++i) {
        v(n - 1, i) = v(i, i);
        v(i, i) = 1.0;
        const double h = d(i + 1);
        if (h != 0.0) {
            for (Eigen::Index k = 0; k <= i; ++k) {
                d(k) = v(k, i + 1) / h;
            }
            for (Eigen::Index j = 0; j <= i; ++j) {
                double g = 0.0;
                for (Eigen::Index k = 0; k <= i; ++k) {
                    g += v(k, i + 1) * v(k, j);
                }
                for (Eigen::Index k = 0; k <= i; ++k) {
                    v(k, j) -= g * d(k);
                }
            }
        }
        for (Eigen::Index k = 0; k <= i; ++k) {
            v(k, i + 1) = 0.0;
        }
    }
    for (Eigen::Index j = 0; j < n; ++j) {
        d(j) = v(n - 1, j);
        v(n - 1, j) = 0.0;
    }
    v(n - 1, n - 1) = 1.0;
    e(0) = 0.0;
}

// Implicit QL iterations on the tridiagonal matrix, rotating vectors_ along; then sorts the
// eigenvalues ascending with their vectors.
bool SymmetricEigen::diagonalize() {
    Eigen::MatrixXd& v = vectors_;
    Eigen::VectorXd& d = values_;
    Eigen::VectorXd& e = off_diagonal_;
    const Eigen::Index n = v.rows();
    for (Eigen::Index i = 1; i < n; ++i) {
        e(i - 1) = e(i);
    }
    e(n - 1) = 0.0;
    double shift_sum = 0.0;
    double norm_estimate = 0.0;
    const double eps = std::numeric_limits<double>::epsilon();
    for (Eigen::Index l = 0; l < n; ++l) {
        // Find a small sub-diagonal element.
        norm_estimate = std::fmax(norm_estimate, std::fabs(d(l)) + std::fabs(e(l)));
        Eigen::Index m = l;
        while (m < n - 1 && std::fabs(e(m)) > eps * norm_estimate) {
            ++m;
        }
        // m == l: d(l) is already an eigenvalue. Otherwise iterate.
        if (m > l) {
            int iterations = 0;
            do {
                if (++iterations > kMaxQlIterations) {
                    return false;
                }
                // The implicit shift.
                double g = d(l);
                double p = (d(l + 1) - g) / (2.0 * e(l));
                double r = hypotenuse(p, 1.0);
                if (p < 0.0) {
                    r = -r;
                }
                d(l) = e(l) / (p + r);
                d(l + 1) = e(l) * (p + r);
                const double dl1 = d(l + 1);
                double h = g - d(l);
                for (Eigen::Index i = l + 2; i < n; ++i) {
                    d(i) -= h;
                }
                shift_sum += h;
                // The QL transformation.
                p = d(m);
                double c = 1.0;
                double c2 = c;
                double c3 = c;
                const double el1 = e(l + 1);
                double s = 0.0;
                double s2 = 0.0;
                for (Eigen::Index i = m - 1; i >= l; --i) {
                    c3 = c2;
                    c2 = c;
                    s2 = s;
                    g = c * e(i);
                    h = c * p;
                    r = hypotenuse(p, e(i));
                    e(i + 1) = s * r;
                    s = e(i) / r;
                    c = p / r;
                    p = c * d(i) - s * g;
                    d(i + 1) = h + s * (c * g + s * d(i));
                    for (Eigen::Index k = 0; k < n; ++k) {
                        h = v(k, i + 1);
                        v(k, i + 1) = s * v(k, i) + c * h;
                        v(k, i) = c * v(k, i) - s * h;
                    }
                }
                p = -s * s2 * c3 * el1 * e(l) / dl1;
                e(l) = s * p;
                d(l) = c * p;
            } while (std::fabs(e(l)) > eps * norm_estimate);
        }
        d(l) += shift_sum;
        e(l) = 0.0;
    }
    // Selection sort, ascending (n swaps at most; no allocation).
    for (Eigen::Index i = 0; i < n - 1; ++i) {
        Eigen::Index k = i;
        double p = d(i);
        for (Eigen::Index j = i + 1; j < n; ++j) {
            if (d(j) < p) {
                k = j;
                p = d(j);
            }
        }
        if (k != i) {
            d(k) = d(i);
            d(i) = p;
            v.col(i).swap(v.col(k));
        }
    }
    return true;
}

}  // namespace trajswarm
