#pragma once
// CMA-ES (covariance matrix adaptation evolution strategy) with IPOP restarts, as an ask/tell
// engine. Written from N. Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772
// (2016), with the restart scheme of A. Auger, N. Hansen, "A restart CMA evolution strategy with
// increasing population size", IEEE CEC 2005 (IPOP-CMA-ES), and the stagnation criterion of
// N. Hansen, "Benchmarking a BI-population CMA-ES on the BBOB-2009 function testbed", GECCO 2009.
//
// The search runs in normalised coordinates u in [0, 1]^n, x_d = lower_d + u_d (upper_d -
// lower_d), so sigma0 is a fraction of every coordinate's range and C starts as the identity.
// Every iteration is one generation of lambda candidates:
//   z_k ~ N(0, I),  y_k = B D z_k,  u_k = m + sigma y_k                      (C = B D^2 B^T)
// ranked by cost, then with the mu = floor(lambda / 2) best, weights w_i proportional to
// ln((lambda + 1) / 2) - ln i (summing to 1), y_w = sum w_i y_i:
//   m     <- m + sigma y_w
//   p_s   <- (1 - c_s) p_s + sqrt(c_s (2 - c_s) mu_eff) B z_w               (= C^-1/2 y_w)
//   p_c   <- (1 - c_c) p_c + h_s sqrt(c_c (2 - c_c) mu_eff) y_w
//   C     <- (1 - c_1 - c_mu + c_1 (1 - h_s) c_c (2 - c_c)) C + c_1 p_c p_c^T
//            + c_mu sum w_i y_i y_i^T                                 (rank-one and rank-mu)
//            (active CMA, the default: the sum also runs over the lambda - mu worst with
//            negative weights w_i n / |z_i|^2, and the first factor has c_mu sum_all w_i)
//   sigma <- sigma exp((c_s / d_s) (|p_s| / E|N(0, I)| - 1))      (cumulative step-size control)
// with the tutorial's default c_s, d_s, c_c, c_1, c_mu (Table 1; mu_eff from the positive
// weights) and h_s its stall indicator of p_c. B and D are recomputed (symmetric_eigen.hpp) when
// more than 1 / (10 n (c_1 + c_mu)) generations have passed since the last decomposition (the
// tutorial's lazy update; every generation for n = 33, every third for n = 129). If the best and
// the ceil(0.7 lambda)-th cost are equal, sigma is multiplied by exp(0.2 + c_s / d_s) (flat
// fitness).
//
// Bound handling (the box is hard: the cost is only defined inside it): a sample u_k outside
// [0, 1]^n is repaired by projection onto the box, and the repaired point is what is evaluated.
// For the ranking its cost gets a penalty gamma |u_k - repaired|^2, with gamma = (median - best of
// the generation's finite costs) / sigma^2: a repair of one step costs about the spread of the
// generation, whatever the scale of the cost. The updates use the unrepaired y_k, so the
// distribution stays consistent with what was sampled and the penalty pulls the mean back in.
//
// Restarts (restarts = 1): after a generation, the run restarts if any of these holds (tutorial,
// appendix B.3, and Auger & Hansen 2005; evaluated in the normalised coordinates):
//   tol_fun:    the range of the best costs of the last 10 + ceil(30 n / lambda) generations and
//               of all costs of this generation is below tol_fun;
//   tol_x:      sigma |p_c|_d and sigma sqrt(C_dd) are below tol_x * sigma0 for every d;
//   no_effect_axis: m + 0.1 sigma sqrt(D_ii^2) b_i == m, for the axis i = generation mod n;
//   no_effect_coord: m_d + 0.2 sigma sqrt(C_dd) == m_d for some d;
//   condition:  cond(C) > 1e14;
//   stagnation: over the last 20% of the generations (at least 120 + 30 n / lambda, at most
//               20,000), the medians of the most recent 30% of both the best and the median
//               costs per generation are not below those of the oldest 30% (Hansen 2009);
//   numerical:  C is not finite or its decomposition fails.
// A restart multiplies lambda by population_growth (IPOP: 2, at most 1e6), draws a new mean
// uniformly in the box and starts again from sigma0, C = I. The best point of all runs is the
// engine's best. With restarts = 0 the criteria are still evaluated (and counted) but the run
// goes on; only `numerical` then resets C to the identity. Stopping is the Budget's job.
//
// The initial guess is the first run's mean and its first candidate (with z = 0), so it is
// evaluated, as GA's member 0 or PSO's particle 0 are. Without one the first mean is uniform in
// the box.
//
// Parameters (name: default [range]):
//  lambda: 0 [0, 1e6]                 candidates per generation of the first run; 0 = the
//                                     tutorial's 4 + floor(3 ln n) (14 for n = 33).
//  sigma0: 0.3 [1e-9, 1]              initial step, fraction of each coordinate's range.
//  restarts: 1 [0, 1]                 IPOP restarts on (1) or off (0).
//  population_growth: 2 [1, 10]       lambda factor per restart.
//  tol_fun: 1e-12 [0, 1e300]          see tol_fun above (absolute, in cost units).
//  tol_x: 1e-12 [0, 1]                see tol_x above (relative to sigma0).
//  active: 1 [0, 1]                   active CMA (tutorial, eqs. 49-53 and 47): the lambda - mu
//                                     worst candidates enter the rank-mu update with negative
//                                     weights w_i n / |z_i|^2 (scaled down to keep C positive
//                                     definite); the mean's update is unchanged.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trajswarm/optim/algorithms/symmetric_eigen.hpp"
#include "trajswarm/optim/algorithms/typed_parameters.hpp"
#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm {

// Why a run restarted (or, with restarts off, would have). Values are stored in snapshots.
enum class CmaRestartReason {
    none = 0,
    tol_fun = 1,
    tol_x = 2,
    no_effect_axis = 3,
    no_effect_coord = 4,
    condition = 5,
    stagnation = 6,
    numerical = 7,
};

const char* to_string(CmaRestartReason reason);

// The parameters above: the initialisers are the defaults, visit() lists names, ranges and
// descriptions (typed_parameters.hpp).
struct CmaEsParameters {
    std::size_t lambda = 0;  // 0: 4 + floor(3 ln n)
    double sigma0 = 0.3;
    bool restarts = true;
    double population_growth = 2;
    double tol_fun = 1e-12;
    double tol_x = 1e-12;
    bool active = true;

    static constexpr const char* kAlgorithm = "cmaes";
    static constexpr double kMaxLambda = 1e6;
    // The one list: member, name, range, description.
    template <typename Self, typename Visitor>
    static void visit(Self& p, Visitor&& field) {
        field(p.lambda, "lambda", 0, kMaxLambda,
              "candidates per generation; 0 = 4 + floor(3 ln n)");
        field(p.sigma0, "sigma0", 1e-9, 1, "initial step, fraction of each coordinate's range");
        field(p.restarts, "restarts", 0, 1, "IPOP restarts with a growing population: 1 on, 0 off");
        field(p.population_growth, "population_growth", 1, 10, "lambda factor at each restart");
        field(p.tol_fun, "tol_fun", 0, 1e300, "restart when recent costs vary less than this");
        field(p.tol_x, "tol_x", 0, 1, "restart when the steps fall below this times sigma0");
        field(p.active, "active", 0, 1,
              "active CMA: the worst half's negative weights in C's update: 1 on, 0 off");
    }
};

class CmaEs : public TypedEngine<CmaEsParameters> {
  public:
    // Throws Error for lambda 1.
    CmaEs(const Bounds& bounds, std::uint64_t seed, const Parameters& parameters = {});

    // Budget hook (algorithm_registry.hpp): unless overridden, lambda = max_evaluations / 235
    // within [14, 42]; 0 (automatic) without max_evaluations.
    static void fit_to_budget(AlgorithmParameters& parameters, const AlgorithmParameters& overrides,
                              const Budget& budget);

    std::size_t population_size() const { return lambda_; }  // of the current run
    std::uint64_t restarts() const { return restarts_; }     // restarts made so far
    // Times a criterion fired (equal to restarts() when restarts are on).
    std::uint64_t stops_detected() const { return stops_detected_; }
    CmaRestartReason last_stop_reason() const { return last_stop_reason_; }
    double sigma() const { return sigma_; }  // current step, normalised coordinates
    std::uint64_t generation() const { return generation_; }  // of the current run
    // The current run's mean and covariance C, in normalised coordinates.
    const Eigen::VectorXd& mean() const { return mean_; }
    const Eigen::MatrixXd& covariance() const { return covariance_; }

    // Starts the first run from this distribution instead of (initial guess or uniform, sigma0,
    // C = I): mean, step and covariance in normalised coordinates (cma_es_warm_start.cpp). For a
    // search that continues another one (coarse-to-fine: a coarse run's state mapped through the
    // refinement). Only before the first ask; the candidates are drawn around `mean` (no initial
    // guess is evaluated first). A later IPOP restart starts afresh as usual. Throws Error for a
    // wrong size, a mean outside [0, 1]^n, a step outside (0, 1e6] or a covariance that is not
    // finite, symmetric and positive definite.
    void warm_start(const Eigen::VectorXd& mean, double sigma, const Eigen::MatrixXd& covariance);

  protected:
    void propose(std::vector<std::vector<double>>& points) override;
    double absorb(const std::vector<Candidate>& batch, const std::vector<double>& costs) override;
    void snapshot_fields(SnapshotArchive& archive) override;

  private:
    void set_strategy_parameters(std::size_t lambda);
    void start_run();
    void decompose();
    void rank(const std::vector<double>& costs);
    void update_distribution();
    void record_generation(const std::vector<double>& costs);
    CmaRestartReason stop_criterion() const;
    bool stagnated() const;
    double history_median(const std::vector<double>& ring, std::uint64_t from_back,
                          std::uint64_t count) const;

    // Parameters.
    std::size_t first_lambda_;   // params_.lambda, or the automatic value
    std::vector<double> range_;  // upper - lower per coordinate

    // Strategy parameters of the current lambda (derived, not stored in snapshots).
    std::size_t lambda_ = 0;
    std::size_t mu_ = 0;
    std::vector<double> weights_;
    std::vector<double> negative_weights_;  // ranks mu + 1 .. lambda (active CMA), else empty
    double negative_sum_ = 0;               // their sum (<= 0)
    double mu_eff_ = 0, c_sigma_ = 0, d_sigma_ = 0, c_c_ = 0, c_1_ = 0, c_mu_ = 0;
    double chi_n_ = 0;      // E|N(0, I)|
    double eigen_gap_ = 0;  // generations between decompositions

    // State.
    bool run_started_ = false;  // false before the first run and after a restart was decided
    std::uint64_t restarts_ = 0;
    std::uint64_t stops_detected_ = 0;
    CmaRestartReason last_stop_reason_ = CmaRestartReason::none;
    std::uint64_t generation_ = 0;        // completed generations of the current run
    std::uint64_t eigen_generation_ = 0;  // generation_ at the last decomposition
    double sigma_ = 0;
    double path_decay_ = 1;  // (1 - c_s)^(2 generation_), for h_s
    Eigen::VectorXd mean_, path_sigma_, path_c_;
    Eigen::MatrixXd covariance_, basis_;  // C and B
    Eigen::VectorXd axis_lengths_;        // D (square roots of C's eigenvalues)
    Eigen::MatrixXd z_, y_;               // the generation's samples, one per column
    std::vector<double> repair_squared_;  // |u_k - repaired u_k|^2
    double current_range_ = 0;            // of the costs just absorbed (used within absorb)

    // Per-run histories for tol_fun and stagnation (rings of kHistory generations).
    std::vector<double> best_history_, median_history_;

    // Scratch (sized with lambda or n, never serialised).
    SymmetricEigen eigen_;
    std::vector<double> ranked_costs_;
    std::vector<double> ranked_negative_;  // this generation's active weights, by rank
    std::vector<std::size_t> order_;
    mutable std::vector<double> scratch_;
    Eigen::VectorXd y_w_, z_w_, step_;
};

}  // namespace trajswarm
