// CmaEs::warm_start: the first run begins from a given distribution (cma_es.hpp).
#include <algorithm>
#include <cmath>
#include <string>

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/cma_es.hpp"

namespace trajswarm {

void CmaEs::warm_start(const Eigen::VectorXd& mean, double sigma,
                       const Eigen::MatrixXd& covariance) {
    const Eigen::Index dim = static_cast<Eigen::Index>(dimension());
    if (evaluations() > 0 || run_started_ || restarts_ > 0) {
        throw Error("cmaes warm_start: only before the first ask");
    }
    if (mean.size() != dim || covariance.rows() != dim || covariance.cols() != dim) {
        throw Error("cmaes warm_start: a distribution of dimension " + std::to_string(mean.size()) +
                    ", expected " + std::to_string(dim));
    }
    for (Eigen::Index i = 0; i < dim; ++i) {
        if (!(mean(i) >= 0.0 && mean(i) <= 1.0)) {
            throw Error("cmaes warm_start: mean outside the normalised box");
        }
    }
    if (!(sigma > 0.0 && sigma <= 1e6)) {
        throw Error("cmaes warm_start: step " + std::to_string(sigma) + " outside (0, 1e6]");
    }
    if (!covariance.allFinite() || !covariance.isApprox(covariance.transpose(), 1e-12) ||
        !eigen_.compute(covariance) || !(eigen_.values().minCoeff() > 0.0)) {
        throw Error("cmaes warm_start: covariance not symmetric positive definite");
    }
    set_strategy_parameters(lambda_);
    z_.setZero();  // defined bytes in a snapshot taken before the first ask
    y_.setZero();
    std::fill(repair_squared_.begin(), repair_squared_.end(), 0.0);
    mean_ = mean;
    sigma_ = sigma;
    path_decay_ = 1.0;
    path_sigma_.setZero();
    path_c_.setZero();
    covariance_ = covariance;
    generation_ = 0;
    decompose();  // B, D from the decomposition above; eigen_generation_ = 0
    run_started_ = true;
}

}  // namespace trajswarm
