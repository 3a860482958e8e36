#include "trajswarm/optim/algorithms/cma_es.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trajswarm/core/error.hpp"
#include "trajswarm/core/random.hpp"
#include "trajswarm/optim/algorithms/typed_parameters.hpp"

namespace trajswarm {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Generations kept per run for tol_fun and stagnation (the stagnation window's upper bound).
constexpr std::size_t kHistory = 20000;
constexpr double kMaxLambda = CmaEsParameters::kMaxLambda;
constexpr double kMaxCondition = 1e14;
// sigma is a step in the unit box: far beyond it every sample is repaired onto a corner.
constexpr double kMaxSigma = 1e6;
constexpr double kMinSigma = 1e-300;

// An Eigen vector as a snapshot field: its size, then the entries. Reading checks the size.
void vector_field(SnapshotArchive& archive, Eigen::VectorXd& v, Eigen::Index expected) {
    std::uint64_t size = static_cast<std::uint64_t>(v.size());
    archive.length(size, 8);
    if (archive.reading()) {
        if (size != static_cast<std::uint64_t>(expected)) {
            throw Error("restore: cmaes snapshot vector of " + std::to_string(size) +
                        " entries, expected " + std::to_string(expected));
        }
        v.resize(expected);
    }
    for (Eigen::Index i = 0; i < v.size(); ++i) {
        archive.field(v(i));
    }
}

// An Eigen matrix: rows, columns, then the entries column by column. Reading checks the shape.
void matrix_field(SnapshotArchive& archive, Eigen::MatrixXd& m, Eigen::Index rows,
                  Eigen::Index cols) {
    std::uint64_t r = static_cast<std::uint64_t>(m.rows());
    std::uint64_t c = static_cast<std::uint64_t>(m.cols());
    archive.field(r);
    archive.field(c);
    if (archive.reading()) {
        if (r != static_cast<std::uint64_t>(rows) || c != static_cast<std::uint64_t>(cols)) {
            throw Error("restore: cmaes snapshot matrix of the wrong shape");
        }
        m.resize(rows, cols);
    }
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
        for (Eigen::Index i = 0; i < m.rows(); ++i) {
            archive.field(m(i, j));
        }
    }
}

}  // namespace

const char* to_string(CmaRestartReason reason) {
    switch (reason) {
        case CmaRestartReason::none:
            return "none";
        case CmaRestartReason::tol_fun:
            return "tol_fun";
        case CmaRestartReason::tol_x:
            return "tol_x";
        case CmaRestartReason::no_effect_axis:
            return "no_effect_axis";
        case CmaRestartReason::no_effect_coord:
            return "no_effect_coord";
        case CmaRestartReason::condition:
            return "condition";
        case CmaRestartReason::stagnation:
            return "stagnation";
        case CmaRestartReason::numerical:
            return "numerical";
    }
    return "unknown";
}

void CmaEs::fit_to_budget(AlgorithmParameters& parameters, const AlgorithmParameters& overrides,
                          const Budget& budget) {
    if (overrides.count("lambda") != 0) {
        return;
    }
    // A larger population when the budget allows it: lambda = max_evaluations / 235 (at
    // least 235 generations), within [14, 42] (the engine's 4 + floor(3 ln n) and three
    // times it for the shipped scenarios' n = 33). Measured on those scenarios, seeds 1..10
    // (docs/algorithms.md): at 9,901 and 20,000 evaluations 42 put our best median at or
    // below the best pagmo anchor's in 4 of 6 cells, 14 and 28 in 3; at 2,000 and 4,000 the
    // engine's 14 was 5 to 54% lower than 42. Without max_evaluations: the engine's value.
    // (Those figures are of the classical update; with active CMA, the default since, 42 is at
    // or below the best anchor in all 6 cells: docs/algorithms.md.)
    constexpr double kGenerationsAtLeast = 235;
    parameters["lambda"] = budget.max_evaluations > 0
                               ? std::clamp(std::floor(static_cast<double>(budget.max_evaluations) /
                                                       kGenerationsAtLeast),
                                            14.0, 42.0)
                               : 0.0;
}

CmaEs::CmaEs(const Bounds& bounds, std::uint64_t seed, const Parameters& parameters)
    : TypedEngine(bounds, seed, parameters), first_lambda_(params_.lambda) {
    const std::size_t n = dimension();
    if (first_lambda_ == 1) {
        throw Error(
            "parameter 'lambda' of algorithm 'cmaes' must be 0 (automatic) or at least 2, got 1");
    }
    if (first_lambda_ == 0) {
        first_lambda_ =
            4 + static_cast<std::size_t>(std::floor(3.0 * portable_log(static_cast<double>(n))));
    }
    range_.resize(n);
    for (std::size_t d = 0; d < n; ++d) {
        range_[d] = this->bounds().upper[d] - this->bounds().lower[d];
    }
    lambda_ = first_lambda_;
    best_history_.assign(kHistory, 0.0);
    median_history_.assign(kHistory, 0.0);
    scratch_.assign(kHistory, 0.0);  // history medians; grown with lambda if needed
    const Eigen::Index dim = static_cast<Eigen::Index>(n);
    eigen_.resize(dim);
    mean_.setZero(dim);
    path_sigma_.setZero(dim);
    path_c_.setZero(dim);
    covariance_.setIdentity(dim, dim);
    basis_.setIdentity(dim, dim);
    axis_lengths_.setOnes(dim);
    y_w_.setZero(dim);
    z_w_.setZero(dim);
    step_.setZero(dim);
}

// The tutorial's defaults (Table 1) for this lambda, with positive recombination weights only.
void CmaEs::set_strategy_parameters(std::size_t lambda) {
    const double n = static_cast<double>(dimension());
    lambda_ = lambda;
    mu_ = std::max<std::size_t>(1, lambda / 2);
    weights_.resize(mu_);
    const double log_half = portable_log((static_cast<double>(lambda) + 1.0) / 2.0);
    double sum = 0.0;
    for (std::size_t i = 0; i < mu_; ++i) {
        weights_[i] = log_half - portable_log(static_cast<double>(i + 1));
        sum += weights_[i];
    }
    double sum_squares = 0.0;
    for (double& w : weights_) {
        w /= sum;
        sum_squares += w * w;
    }
    mu_eff_ = 1.0 / sum_squares;
    c_sigma_ = (mu_eff_ + 2.0) / (n + mu_eff_ + 5.0);
    d_sigma_ = 1.0 + 2.0 * std::max(0.0, std::sqrt((mu_eff_ - 1.0) / (n + 1.0)) - 1.0) + c_sigma_;
    c_c_ = (4.0 + mu_eff_ / n) / (n + 4.0 + 2.0 * mu_eff_ / n);
    c_1_ = 2.0 / ((n + 1.3) * (n + 1.3) + mu_eff_);
    c_mu_ = std::min(1.0 - c_1_,
                     2.0 * (mu_eff_ - 2.0 + 1.0 / mu_eff_) / ((n + 2.0) * (n + 2.0) + mu_eff_));
    // Active CMA: w'_i = ln((lambda + 1) / 2) - ln i for the worst lambda - mu ranks, scaled to
    // sum to -min(1 + c_1 / c_mu, 1 + 2 mu_eff^- / (mu_eff + 2), (1 - c_1 - c_mu) / (n c_mu)).
    negative_weights_.clear();
    negative_sum_ = 0.0;
    if (params_.active && lambda > mu_) {
        double raw_sum = 0.0, raw_squares = 0.0;
        for (std::size_t i = mu_; i < lambda; ++i) {
            const double w = log_half - portable_log(static_cast<double>(i + 1));
            negative_weights_.push_back(w);
            raw_sum += w;
            raw_squares += w * w;
        }
        if (raw_sum < 0.0) {
            const double mu_eff_negative = raw_sum * raw_sum / raw_squares;
            const double scale =
                std::min({1.0 + c_1_ / c_mu_, 1.0 + 2.0 * mu_eff_negative / (mu_eff_ + 2.0),
                          (1.0 - c_1_ - c_mu_) / (n * c_mu_)});
            for (double& w : negative_weights_) {
                w *= scale / -raw_sum;
                negative_sum_ += w;
            }
        } else {
            negative_weights_.clear();
        }
    }
    chi_n_ = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
    eigen_gap_ = 1.0 / (10.0 * n * (c_1_ + c_mu_));

    const Eigen::Index dim = static_cast<Eigen::Index>(dimension());
    z_.resize(dim, static_cast<Eigen::Index>(lambda));
    y_.resize(dim, static_cast<Eigen::Index>(lambda));
    repair_squared_.resize(lambda);
    ranked_costs_.resize(lambda);
    ranked_negative_.resize(negative_weights_.size());
    order_.resize(lambda);
    if (scratch_.size() < lambda) {
        scratch_.resize(lambda);
    }
}

void CmaEs::start_run() {
    set_strategy_parameters(lambda_);
    const std::size_t n = dimension();
    if (restarts_ == 0 && has_initial_guess()) {
        const std::vector<double>& guess = initial_guess();
        for (std::size_t d = 0; d < n; ++d) {
            mean_(static_cast<Eigen::Index>(d)) =
                range_[d] > 0.0 ? (guess[d] - bounds().lower[d]) / range_[d] : 0.5;
        }
    } else {
        for (std::size_t d = 0; d < n; ++d) {
            mean_(static_cast<Eigen::Index>(d)) = random().uniform();
        }
    }
    sigma_ = params_.sigma0;
    path_decay_ = 1.0;
    path_sigma_.setZero();
    path_c_.setZero();
    covariance_.setIdentity();
    basis_.setIdentity();
    axis_lengths_.setOnes();
    generation_ = 0;
    eigen_generation_ = 0;
    run_started_ = true;
}

void CmaEs::propose(std::vector<std::vector<double>>& points) {
    if (!run_started_) {
        start_run();
    }
    const std::size_t n = dimension();
    const Eigen::Index dim = static_cast<Eigen::Index>(n);
    const Bounds& box = bounds();
    const bool guess_first = restarts_ == 0 && generation_ == 0 && has_initial_guess();
    points.resize(lambda_);
    for (std::size_t k = 0; k < lambda_; ++k) {
        const Eigen::Index col = static_cast<Eigen::Index>(k);
        double* z = z_.col(col).data();
        if (k == 0 && guess_first) {
            std::fill(z, z + n, 0.0);  // the mean itself: the initial guess
        } else {
            random().normals(z, n);
        }
        for (Eigen::Index d = 0; d < dim; ++d) {
            step_(d) = axis_lengths_(d) * z[d];
        }
        std::vector<double>& x = points[k];
        x.resize(n);
        double repair = 0.0;
        for (Eigen::Index i = 0; i < dim; ++i) {
            double y = 0.0;
            for (Eigen::Index j = 0; j < dim; ++j) {
                y += basis_(i, j) * step_(j);
            }
            y_(i, col) = y;
            const double u = mean_(i) + sigma_ * y;
            double repaired = u;
            if (!(u >= 0.0)) {  // also NaN
                repaired = 0.0;
            } else if (u > 1.0) {
                repaired = 1.0;
            }
            repair += (u - repaired) * (u - repaired);
            const std::size_t c = static_cast<std::size_t>(i);
            const double value = box.lower[c] + repaired * range_[c];
            x[c] = std::min(std::max(value, box.lower[c]), box.upper[c]);
        }
        repair_squared_[k] = repair;
        if (k == 0 && guess_first) {
            x = initial_guess();  // exactly, not through the normalisation's rounding
        }
    }
}

// Penalised costs of the repaired samples, and the ranking (ties: lower index).
void CmaEs::rank(const std::vector<double>& costs) {
    std::size_t finite = 0;
    for (double cost : costs) {
        if (std::isfinite(cost)) {
            scratch_[finite++] = cost;
        }
    }
    double gamma = 0.0;
    if (finite > 0) {
        const double best = *std::min_element(scratch_.begin(), scratch_.begin() + finite);
        std::nth_element(scratch_.begin(), scratch_.begin() + finite / 2,
                         scratch_.begin() + finite);
        double spread = scratch_[finite / 2] - best;
        if (!(spread > 0.0)) {
            spread = std::fabs(best) > 0.0 ? std::fabs(best) : 1.0;
        }
        gamma = spread / (sigma_ * sigma_);
    }
    for (std::size_t k = 0; k < lambda_; ++k) {
        double ranked = costs[k];
        if (repair_squared_[k] > 0.0) {
            ranked =
                std::isfinite(repair_squared_[k]) ? ranked + gamma * repair_squared_[k] : kInfinity;
        }
        ranked_costs_[k] = std::isnan(ranked) ? kInfinity : ranked;
        order_[k] = k;
    }
    std::sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
        return ranked_costs_[a] < ranked_costs_[b] ||
               (ranked_costs_[a] == ranked_costs_[b] && a < b);
    });
}

void CmaEs::update_distribution() {
    const Eigen::Index dim = static_cast<Eigen::Index>(dimension());
    const double n = static_cast<double>(dimension());
    y_w_.setZero();
    z_w_.setZero();
    for (std::size_t i = 0; i < mu_; ++i) {
        const Eigen::Index col = static_cast<Eigen::Index>(order_[i]);
        for (Eigen::Index d = 0; d < dim; ++d) {
            y_w_(d) += weights_[i] * y_(d, col);
            z_w_(d) += weights_[i] * z_(d, col);
        }
    }
    for (Eigen::Index d = 0; d < dim; ++d) {
        mean_(d) += sigma_ * y_w_(d);
    }
    // p_sigma with C^-1/2 y_w = B z_w (B, D those the samples were drawn with).
    const double sigma_factor = std::sqrt(c_sigma_ * (2.0 - c_sigma_) * mu_eff_);
    double path_sigma_squared = 0.0;
    for (Eigen::Index i = 0; i < dim; ++i) {
        double bz = 0.0;
        for (Eigen::Index j = 0; j < dim; ++j) {
            bz += basis_(i, j) * z_w_(j);
        }
        path_sigma_(i) = (1.0 - c_sigma_) * path_sigma_(i) + sigma_factor * bz;
        path_sigma_squared += path_sigma_(i) * path_sigma_(i);
    }
    ++generation_;
    path_decay_ *= (1.0 - c_sigma_) * (1.0 - c_sigma_);
    const double path_sigma_norm = std::sqrt(path_sigma_squared);
    const bool h_sigma =
        path_sigma_norm / std::sqrt(1.0 - path_decay_) < (1.4 + 2.0 / (n + 1.0)) * chi_n_;
    const double c_factor = h_sigma ? std::sqrt(c_c_ * (2.0 - c_c_) * mu_eff_) : 0.0;
    for (Eigen::Index d = 0; d < dim; ++d) {
        path_c_(d) = (1.0 - c_c_) * path_c_(d) + c_factor * y_w_(d);
    }
    // Active CMA: the negative weights of the worst ranks, times n / |C^-1/2 y_k|^2 = n / |z_k|^2
    // (tutorial, eq. 46), so that a long unlucky step cannot shrink C too much.
    for (std::size_t k = 0; k < negative_weights_.size(); ++k) {
        const Eigen::Index col = static_cast<Eigen::Index>(order_[mu_ + k]);
        const double z_squared = z_.col(col).squaredNorm();
        ranked_negative_[k] = z_squared > 0.0 ? negative_weights_[k] * n / z_squared : 0.0;
    }
    // Rank-one and rank-mu updates, lower triangle computed and mirrored.
    const double keep =
        1.0 - c_1_ - c_mu_ * (1.0 + negative_sum_) + (h_sigma ? 0.0 : c_1_ * c_c_ * (2.0 - c_c_));
    for (Eigen::Index j = 0; j < dim; ++j) {
        for (Eigen::Index i = j; i < dim; ++i) {
            double rank_mu = 0.0;
            for (std::size_t k = 0; k < mu_; ++k) {
                const Eigen::Index col = static_cast<Eigen::Index>(order_[k]);
                rank_mu += weights_[k] * y_(i, col) * y_(j, col);
            }
            for (std::size_t k = 0; k < negative_weights_.size(); ++k) {
                const Eigen::Index col = static_cast<Eigen::Index>(order_[mu_ + k]);
                rank_mu += ranked_negative_[k] * y_(i, col) * y_(j, col);
            }
            const double value =
                keep * covariance_(i, j) + c_1_ * path_c_(i) * path_c_(j) + c_mu_ * rank_mu;
            covariance_(i, j) = value;
            covariance_(j, i) = value;
        }
    }
    // Cumulative step-size adaptation, then the tutorial's flat-fitness escape.
    sigma_ *= portable_exp((c_sigma_ / d_sigma_) * (path_sigma_norm / chi_n_ - 1.0));
    const std::size_t flat_rank =
        static_cast<std::size_t>(std::ceil(0.7 * static_cast<double>(lambda_))) - 1;
    if (ranked_costs_[order_[0]] == ranked_costs_[order_[std::min(flat_rank, lambda_ - 1)]]) {
        sigma_ *= portable_exp(0.2 + c_sigma_ / d_sigma_);
    }
    sigma_ = std::min(std::max(sigma_, kMinSigma), kMaxSigma);
}

void CmaEs::decompose() {
    basis_ = eigen_.vectors();
    for (Eigen::Index i = 0; i < axis_lengths_.size(); ++i) {
        axis_lengths_(i) = std::sqrt(std::max(eigen_.values()(i), 0.0));
    }
    eigen_generation_ = generation_;
}

void CmaEs::record_generation(const std::vector<double>& costs) {
    const std::size_t slot = static_cast<std::size_t>((generation_ - 1) % kHistory);
    std::copy(costs.begin(), costs.end(), scratch_.begin());
    const std::size_t middle = costs.size() / 2;
    std::nth_element(scratch_.begin(), scratch_.begin() + middle, scratch_.begin() + costs.size());
    median_history_[slot] = scratch_[middle];
    best_history_[slot] = *std::min_element(costs.begin(), costs.end());
}

// Median of the `count` generations that end `from_back` generations before the current one.
double CmaEs::history_median(const std::vector<double>& ring, std::uint64_t from_back,
                             std::uint64_t count) const {
    const std::uint64_t last = generation_ - from_back;  // 1-based generation number
    for (std::uint64_t k = 0; k < count; ++k) {
        scratch_[k] = ring[static_cast<std::size_t>((last - 1 - k) % kHistory)];
    }
    const std::size_t middle = static_cast<std::size_t>(count / 2);
    std::nth_element(scratch_.begin(), scratch_.begin() + middle, scratch_.begin() + count);
    return scratch_[middle];
}

bool CmaEs::stagnated() const {
    const double n = static_cast<double>(dimension());
    const double lambda = static_cast<double>(lambda_);
    const std::uint64_t minimum = 120 + static_cast<std::uint64_t>(std::ceil(30.0 * n / lambda));
    std::uint64_t window = static_cast<std::uint64_t>(std::ceil(0.2 * generation_));
    window = std::min<std::uint64_t>(std::max(window, minimum), kHistory);
    if (generation_ < window) {
        return false;
    }
    const std::uint64_t part = std::max<std::uint64_t>(1, (3 * window) / 10);
    const std::uint64_t old_from_back = window - part;
    return history_median(best_history_, 0, part) >=
               history_median(best_history_, old_from_back, part) &&
           history_median(median_history_, 0, part) >=
               history_median(median_history_, old_from_back, part);
}

CmaRestartReason CmaEs::stop_criterion() const {
    const Eigen::Index dim = static_cast<Eigen::Index>(dimension());
    const double n = static_cast<double>(dimension());
    // tol_fun: the best costs of the recent generations, and this generation's range.
    const std::uint64_t fun_window = std::min<std::uint64_t>(
        10 + static_cast<std::uint64_t>(std::ceil(30.0 * n / static_cast<double>(lambda_))),
        kHistory);
    if (generation_ >= fun_window && current_range_ < params_.tol_fun) {
        double low = kInfinity;
        double high = -kInfinity;
        for (std::uint64_t k = 0; k < fun_window; ++k) {
            const double value =
                best_history_[static_cast<std::size_t>((generation_ - 1 - k) % kHistory)];
            low = std::min(low, value);
            high = std::max(high, value);
        }
        if (high - low < params_.tol_fun) {
            return CmaRestartReason::tol_fun;
        }
    }
    bool small_steps = true;
    bool coordinate_without_effect = false;
    for (Eigen::Index d = 0; d < dim; ++d) {
        const double deviation = sigma_ * std::sqrt(covariance_(d, d));
        if (!(sigma_ * std::fabs(path_c_(d)) < params_.tol_x * params_.sigma0 &&
              deviation < params_.tol_x * params_.sigma0)) {
            small_steps = false;
        }
        if (mean_(d) + 0.2 * deviation == mean_(d)) {
            coordinate_without_effect = true;
        }
    }
    if (small_steps) {
        return CmaRestartReason::tol_x;
    }
    const Eigen::Index axis = static_cast<Eigen::Index>(generation_ % dimension());
    bool axis_without_effect = true;
    for (Eigen::Index d = 0; d < dim; ++d) {
        if (mean_(d) + 0.1 * sigma_ * axis_lengths_(axis) * basis_(d, axis) != mean_(d)) {
            axis_without_effect = false;
            break;
        }
    }
    if (axis_without_effect) {
        return CmaRestartReason::no_effect_axis;
    }
    if (coordinate_without_effect) {
        return CmaRestartReason::no_effect_coord;
    }
    const double longest = axis_lengths_.maxCoeff();
    const double shortest = axis_lengths_.minCoeff();
    if (!(longest * longest <= kMaxCondition * shortest * shortest)) {
        return CmaRestartReason::condition;
    }
    if (stagnated()) {
        return CmaRestartReason::stagnation;
    }
    return CmaRestartReason::none;
}

double CmaEs::absorb(const std::vector<Candidate>&, const std::vector<double>& costs) {
    rank(costs);
    update_distribution();
    record_generation(costs);
    const auto [lowest, highest] = std::minmax_element(costs.begin(), costs.end());
    current_range_ = *highest - *lowest;  // NaN or inf with infinite costs: no tol_fun
    if (std::isnan(current_range_)) {
        current_range_ = kInfinity;
    }

    CmaRestartReason reason = CmaRestartReason::none;
    if (static_cast<double>(generation_ - eigen_generation_) > eigen_gap_) {
        if (eigen_.compute(covariance_)) {
            decompose();
        } else {
            reason = CmaRestartReason::numerical;
        }
    }
    if (reason == CmaRestartReason::none && !std::isfinite(sigma_)) {
        reason = CmaRestartReason::numerical;
    }
    if (reason == CmaRestartReason::none) {
        reason = stop_criterion();
    }
    if (reason != CmaRestartReason::none) {
        ++stops_detected_;
        last_stop_reason_ = reason;
        if (params_.restarts) {
            ++restarts_;
            lambda_ = static_cast<std::size_t>(std::min(
                kMaxLambda, std::floor(static_cast<double>(lambda_) * params_.population_growth)));
            run_started_ = false;
        } else if (reason == CmaRestartReason::numerical) {
            covariance_.setIdentity();
            basis_.setIdentity();
            axis_lengths_.setOnes();
            path_c_.setZero();
            path_sigma_.setZero();
            eigen_generation_ = generation_;
        }
    }
    return mean_of_finite(costs);
}

void CmaEs::snapshot_fields(SnapshotArchive& archive) {
    const Eigen::Index dim = static_cast<Eigen::Index>(dimension());
    archive.field(run_started_);
    archive.field(restarts_);
    archive.field(stops_detected_);
    archive.enumeration(last_stop_reason_, CmaRestartReason::numerical, "cmaes stop reason");
    std::uint64_t lambda = lambda_;
    archive.field(lambda);
    if (archive.reading()) {
        if (lambda < 2 || lambda > static_cast<std::uint64_t>(kMaxLambda)) {
            throw Error("restore: corrupt cmaes population size " + std::to_string(lambda));
        }
        set_strategy_parameters(static_cast<std::size_t>(lambda));
    }
    archive.field(generation_);
    archive.field(eigen_generation_);
    archive.field(sigma_);
    archive.field(path_decay_);
    vector_field(archive, mean_, dim);
    vector_field(archive, path_sigma_, dim);
    vector_field(archive, path_c_, dim);
    matrix_field(archive, covariance_, dim, dim);
    matrix_field(archive, basis_, dim, dim);
    vector_field(archive, axis_lengths_, dim);
    if (run_started_) {
        const Eigen::Index cols = static_cast<Eigen::Index>(lambda_);
        matrix_field(archive, z_, dim, cols);
        matrix_field(archive, y_, dim, cols);
        archive.field(repair_squared_);
        if (archive.reading() && repair_squared_.size() != lambda_) {
            throw Error("restore: corrupt cmaes snapshot (repairs)");
        }
    }
    // The history rings, oldest generation first.
    const std::uint64_t expected_kept = std::min<std::uint64_t>(generation_, kHistory);
    std::uint64_t kept = expected_kept;
    archive.length(kept, 16);
    if (kept != expected_kept) {
        throw Error("restore: corrupt cmaes snapshot (history)");
    }
    for (std::uint64_t k = kept; k > 0; --k) {
        const std::size_t slot = static_cast<std::size_t>((generation_ - k) % kHistory);
        archive.field(best_history_[slot]);
        archive.field(median_history_[slot]);
    }
}

}  // namespace trajswarm
