#include "trajswarm/planning/coarse_to_fine.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <utility>

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/algorithm_registry.hpp"
#include "trajswarm/optim/algorithms/cma_es.hpp"
#include "trajswarm/planning/path_refinement.hpp"
#include "trajswarm/planning/plan_defaults.hpp"

namespace trajswarm {
namespace {

constexpr const char* kCoarsePoints = "coarse_control_points";
constexpr const char* kCoarseFraction = "coarse_fraction";
constexpr const char* kFineSigma0 = "fine_sigma0";
constexpr const char* kFineWarmStart = "fine_warm_start";
constexpr const char* kFineIsotropicShare = "fine_isotropic_share";

const std::vector<ParameterSpec> kPlannerSpecs = {
    {kCoarsePoints, 8, 0, 1000, true,
     "coarse stage with at most this many free control points when the path has more (0: off)"},
    {kCoarseFraction, 0.5, 0.01, 0.99, false,
     "share of max_evaluations the coarse stage may spend"},
    {kFineSigma0, 0.05, 1e-9, 1, false,
     "CMA-ES's sigma0 in the fine stage when it does not continue the coarse run's distribution"},
    {kFineWarmStart, 1, 0, 1, true,
     "CMA-ES's fine stage continues the coarse run's mean, step and covariance (1) or starts "
     "afresh at the best point with fine_sigma0 (0)"},
    {kFineIsotropicShare, 0.1, 1e-6, 10, false,
     "warm start: isotropic variance added to the mapped covariance, a share of its mean "
     "variance (the directions the coarse layout cannot express)"},
};

bool is_planner_parameter(const std::string& name) {
    return name == kCoarsePoints || name == kCoarseFraction || name == kFineSigma0 ||
           name == kFineWarmStart || name == kFineIsotropicShare;
}

AlgorithmParameters engine_overrides(const AlgorithmParameters& overrides) {
    AlgorithmParameters out;
    for (const auto& [name, value] : overrides) {
        if (!is_planner_parameter(name)) {
            out[name] = value;
        }
    }
    return out;
}

double planner_parameter(const AlgorithmParameters& overrides, const ParameterSpec& spec) {
    const auto found = overrides.find(spec.name);
    if (found == overrides.end()) {
        return spec.default_value;
    }
    const double value = found->second;
    std::ostringstream text;
    text.precision(17);
    text << value;
    if (!std::isfinite(value) || value < spec.min_value || value > spec.max_value ||
        (spec.integer && value != std::floor(value))) {
        throw Error(std::string("planner parameter '") + spec.name + "' must be " +
                    (spec.integer ? "an integer" : "a number") + " in [" +
                    std::to_string(spec.min_value) + ", " + std::to_string(spec.max_value) +
                    "], got " + text.str());
    }
    return value;
}

// Engine specs followed by the planner's, per algorithm: what the composition reports.
const std::vector<ParameterSpec>& combined_specs(const std::string& algorithm) {
    static const std::map<std::string, std::vector<ParameterSpec>> table = [] {
        std::map<std::string, std::vector<ParameterSpec>> t;
        for (const std::string& name : available_algorithms()) {
            std::vector<ParameterSpec> specs = parameter_specs(name);
            specs.insert(specs.end(), kPlannerSpecs.begin(), kPlannerSpecs.end());
            t.emplace(name, std::move(specs));
        }
        return t;
    }();
    const auto found = table.find(algorithm);
    if (found == table.end()) {
        parameter_specs(algorithm);  // throws the registry's message
    }
    return found->second;
}

std::uint64_t fine_stage_seed(std::uint64_t seed) {
    std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL;  // splitmix64's finaliser
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

class CoarseToFine : public Optimizer {
  public:
    // `parameters`: the engine's resolved for the whole budget plus the planner's.
    CoarseToFine(const std::string& algorithm, const Bounds& bounds, std::uint64_t seed,
                 const AlgorithmParameters& parameters, AlgorithmParameters overrides,
                 const Budget& budget, const PathSpec& path, int coarse_points)
        : Optimizer(algorithm, bounds, seed, combined_specs(algorithm), parameters),
          overrides_(std::move(overrides)),
          budget_(budget),
          fine_model_(path),
          coarse_model_(coarse_spec(path, coarse_points)),
          refinement_(coarse_model_, fine_model_) {
        coarse_budget_ = static_cast<std::uint64_t>(
            std::floor(parameter(kCoarseFraction) * static_cast<double>(budget.max_evaluations)));
        Budget coarse_run = budget;
        coarse_run.max_evaluations = coarse_budget_;
        coarse_ = make_optimizer(algorithm, search_bounds(coarse_model_), seed,
                                 resolve_parameters(algorithm, overrides_, coarse_run));
    }

  protected:
    void propose(std::vector<std::vector<double>>& points) override {
        if (stage_ == 0 && !inner_started_ && has_initial_guess()) {
            const Eigen::VectorXd guess = coarse_model_.initial_guess();
            coarse_->set_initial_guess(
                std::vector<double>(guess.data(), guess.data() + guess.size()));
        }
        inner_started_ = true;
        inner().ask(inner_batch_);
        if (stage_ == 0 && coarse_->evaluations() + inner_batch_.size() > coarse_budget_) {
            // Not even one more coarse batch fits in the coarse share: continue fine from the
            // best so far (or the refined coarse guess, before anything was evaluated).
            std::vector<double> guess = best().x;
            if (guess.empty() && has_initial_guess()) {
                guess.resize(dimension());
                const Eigen::VectorXd coarse_guess = coarse_model_.initial_guess();
                refinement_.refine(coarse_guess.data(), guess.data());
            }
            start_fine_stage(guess);
            inner().ask(inner_batch_);
        }
        points.resize(inner_batch_.size());
        for (std::size_t i = 0; i < inner_batch_.size(); ++i) {
            points[i].resize(dimension());
            if (stage_ == 0) {
                refinement_.refine(inner_batch_[i].x.data(), points[i].data());
            } else {
                std::copy(inner_batch_[i].x.begin(), inner_batch_[i].x.end(), points[i].begin());
            }
        }
    }

    double absorb(const std::vector<Candidate>&, const std::vector<double>& costs) override {
        inner().ask(inner_batch_);  // the pending batch again: its ids
        ids_.resize(inner_batch_.size());
        for (std::size_t i = 0; i < inner_batch_.size(); ++i) {
            ids_[i] = inner_batch_[i].id;
        }
        inner().tell(ids_, costs);
        if (stage_ == 0 && coarse_->evaluations() + costs.size() > coarse_budget_) {
            start_fine_stage(best().x);  // best(): updated with this batch before absorb
        }
        return mean_of_finite(costs);
    }

    // The stage, whether its engine has started, then the stage engine's own snapshot.
    void snapshot_fields(SnapshotArchive& archive) override {
        auto stage = static_cast<std::uint8_t>(stage_);
        archive.field(stage);
        if (stage > 1) {
            throw Error("restore: corrupt coarse-to-fine stage " + std::to_string(stage));
        }
        stage_ = stage;
        archive.field(inner_started_);
        if (!archive.reading()) {
            const std::size_t section = archive.writer().begin_section();
            inner().write_snapshot(archive.writer());
            archive.writer().end_section(section);
            return;
        }
        const std::string bytes = archive.reader().read_string();
        std::unique_ptr<Optimizer> engine =
            Optimizer::restore(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
        const std::size_t expected =
            stage_ == 0 ? static_cast<std::size_t>(coarse_model_.dimension()) : dimension();
        if (engine->name() != name() || engine->dimension() != expected) {
            throw Error("restore: corrupt coarse-to-fine stage engine");
        }
        (stage_ == 0 ? coarse_ : fine_) = std::move(engine);
        if (stage_ == 1) {
            coarse_.reset();
        }
    }

  private:
    static PathSpec coarse_spec(PathSpec path, int points) {
        path.free_control_points = points;
        return path;
    }

    Optimizer& inner() { return stage_ == 0 ? *coarse_ : *fine_; }

    void start_fine_stage(const std::vector<double>& guess) {
        Budget rest = budget_;
        rest.max_evaluations =
            budget_.max_evaluations > evaluations() ? budget_.max_evaluations - evaluations() : 1;
        AlgorithmParameters fine = resolve_parameters(name(), overrides_, rest);
        auto* coarse_cma = dynamic_cast<const CmaEs*>(coarse_.get());
        const bool warm =
            coarse_cma != nullptr && coarse_->evaluations() > 0 && parameter(kFineWarmStart) != 0.0;
        if (!warm && fine.count("sigma0") != 0) {  // CMA-ES: search around the coarse best
            fine["sigma0"] = parameter(kFineSigma0);
        }
        fine_ = make_optimizer(name(), bounds(), fine_stage_seed(seed()), fine);
        if (warm) {
            warm_start_fine_cma(*coarse_cma, dynamic_cast<CmaEs&>(*fine_));
        } else if (!guess.empty()) {
            fine_->set_initial_guess(guess);
        }
        coarse_.reset();
        stage_ = 1;
    }

    // The coarse CMA-ES run's distribution mapped into the fine decision vector: the refinement
    // x_fine = refine(x_coarse) linearised at the coarse mean (central differences, J in
    // normalised coordinates), mean refine(m), step sigma, covariance J C J^T plus an isotropic
    // share of its mean variance for the directions the coarse layout cannot take. Knot
    // insertion is linear in the homogeneous control points, so J is exact up to the weights'
    // rational terms and clamping.
    void warm_start_fine_cma(const CmaEs& coarse, CmaEs& fine) {
        const Bounds coarse_box = search_bounds(coarse_model_);
        const Bounds& fine_box = bounds();
        const std::size_t nc = coarse_box.lower.size();
        const std::size_t nf = dimension();
        std::vector<double> xc(nc), xf(nf), plus(nf), minus(nf);
        const auto to_x = [&](const Eigen::VectorXd& u, std::vector<double>& x) {
            for (std::size_t d = 0; d < nc; ++d) {
                x[d] = coarse_box.lower[d] + u(static_cast<Eigen::Index>(d)) *
                                                 (coarse_box.upper[d] - coarse_box.lower[d]);
            }
        };
        const auto fine_range = [&](std::size_t i) {
            return fine_box.upper[i] - fine_box.lower[i];
        };
        to_x(coarse.mean(), xc);
        refinement_.refine(xc.data(), xf.data());
        Eigen::VectorXd mean(static_cast<Eigen::Index>(nf));
        for (std::size_t i = 0; i < nf; ++i) {
            const double u = fine_range(i) > 0 ? (xf[i] - fine_box.lower[i]) / fine_range(i) : 0.5;
            mean(static_cast<Eigen::Index>(i)) = std::min(1.0, std::max(0.0, u));
        }
        constexpr double h = 1e-6;  // normalised coarse step of the differences
        Eigen::MatrixXd jacobian =
            Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(nc));
        for (std::size_t j = 0; j < nc; ++j) {
            Eigen::VectorXd u = coarse.mean();
            u(static_cast<Eigen::Index>(j)) += h;
            to_x(u, xc);
            refinement_.refine(xc.data(), plus.data());
            u(static_cast<Eigen::Index>(j)) -= 2 * h;
            to_x(u, xc);
            refinement_.refine(xc.data(), minus.data());
            for (std::size_t i = 0; i < nf; ++i) {
                if (fine_range(i) > 0) {
                    jacobian(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
                        (plus[i] - minus[i]) / (2 * h * fine_range(i));
                }
            }
        }
        Eigen::MatrixXd covariance = jacobian * coarse.covariance() * jacobian.transpose();
        covariance = 0.5 * (covariance + covariance.transpose()).eval();
        double extra =
            parameter(kFineIsotropicShare) * covariance.trace() / static_cast<double>(nf);
        if (!(extra > 0.0)) {
            extra = 1.0;
        }
        covariance.diagonal().array() += extra;
        fine.warm_start(mean, coarse.sigma(), covariance);
    }

    AlgorithmParameters overrides_;  // the engine's, as the request gave them
    Budget budget_;
    PathModel fine_model_;
    PathModel coarse_model_;
    PathRefinement refinement_;
    std::uint64_t coarse_budget_ = 0;
    int stage_ = 0;  // 0: coarse engine, 1: fine engine
    bool inner_started_ = false;
    std::unique_ptr<Optimizer> coarse_;
    std::unique_ptr<Optimizer> fine_;
    std::vector<Candidate> inner_batch_;
    std::vector<std::uint64_t> ids_;
};

}  // namespace

const std::vector<ParameterSpec>& coarse_to_fine_parameter_specs() {
    return kPlannerSpecs;
}

int coarse_stage_control_points(const PathSpec* path, const AlgorithmParameters& overrides,
                                const Budget& budget) {
    const int at_most = static_cast<int>(planner_parameter(overrides, kPlannerSpecs[0]));
    planner_parameter(overrides, kPlannerSpecs[1]);  // validated even when unused
    for (std::size_t k = 2; k < kPlannerSpecs.size(); ++k) {
        planner_parameter(overrides, kPlannerSpecs[k]);
    }
    if (path == nullptr || budget.max_evaluations == 0 || at_most == 0 ||
        path->free_control_points <= at_most) {
        return 0;
    }
    return nested_coarse_layout(*path, at_most);
}

std::unique_ptr<Optimizer> make_plan_optimizer(const std::string& algorithm, const Bounds& bounds,
                                               std::uint64_t seed,
                                               const AlgorithmParameters& overrides,
                                               const Budget& budget, const PathSpec* path) {
    const int coarse_points = coarse_stage_control_points(path, overrides, budget);
    const AlgorithmParameters engine = engine_overrides(overrides);
    AlgorithmParameters resolved = resolve_parameters(algorithm, engine, budget);
    if (coarse_points == 0) {
        return make_optimizer(algorithm, bounds, seed, resolved);
    }
    for (const ParameterSpec& spec : kPlannerSpecs) {
        resolved[spec.name] = planner_parameter(overrides, spec);
    }
    return std::make_unique<CoarseToFine>(algorithm, bounds, seed, resolved, engine, budget, *path,
                                          coarse_points);
}

Optimizer::Factory plan_optimizer_factory(const PathSpec* path,
                                          const AlgorithmParameters& overrides,
                                          const Budget& budget) {
    const bool has_path = path != nullptr;
    const PathSpec spec = has_path ? *path : PathSpec{};
    const AlgorithmParameters engine = engine_overrides(overrides);
    return [has_path, spec, engine, overrides, budget](
               const std::string& algorithm, const Bounds& bounds, std::uint64_t seed,
               const AlgorithmParameters& parameters) -> std::unique_ptr<Optimizer> {
        if (parameters.count(kCoarsePoints) == 0) {
            return make_optimizer(algorithm, bounds, seed, parameters);
        }
        const int coarse_points =
            has_path ? coarse_stage_control_points(&spec, overrides, budget) : 0;
        if (coarse_points == 0) {
            throw Error("restore: a coarse-to-fine snapshot without the path it refines");
        }
        return std::make_unique<CoarseToFine>(algorithm, bounds, seed, parameters, engine, budget,
                                              spec, coarse_points);
    };
}

}  // namespace trajswarm
