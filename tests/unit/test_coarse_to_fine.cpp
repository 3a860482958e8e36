// Coarse-to-fine planning (issue 16, item 5): knot insertion keeps the curve exactly (points and
// via parameters, to 1e-12, at many parameters), which layouts nest, and the composition as an
// engine inside PlanSession: fine candidates only, the coarse stage's candidates refined from
// coarse ones, the budget's share, reproducible by seed, and a restore mid-stage (and mid-batch)
// giving the uninterrupted run's results bit for bit. A synthetic cost keeps it fast (< 1 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include "test_support.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/core/random.hpp"
#include "trajswarm/planning/coarse_to_fine.hpp"
#include "trajswarm/planning/path_refinement.hpp"
#include "trajswarm/planning/plan_defaults.hpp"
#include "trajswarm/planning/plan_session.hpp"
#include "trajswarm/planning/planner.hpp"
#include "trajswarm/problem/scenario.hpp"

using namespace trajswarm;

namespace {

const Scenario& two_obstacles() {
    static const Scenario* scenario =
        new Scenario(load_scenario(test::deploy_path("scenarios/two_obstacles.yaml")));
    return *scenario;
}

PathSpec with_points(int points) {
    PathSpec spec = PathModel(two_obstacles().path).spec();
    spec.free_control_points = points;
    return spec;
}

// A coarse decision vector near the initial guess (control points within 0.1 of the range,
// weights anywhere in their range): inside the box, and so are the refined points.
std::vector<double> random_coarse_x(const PathModel& coarse, std::uint64_t seed) {
    Random random(seed);
    const Eigen::VectorXd guess = coarse.initial_guess();
    std::vector<double> x(guess.data(), guess.data() + guess.size());
    const int coordinates = 3 * coarse.spec().free_control_points;
    for (int i = 0; i < coarse.dimension(); ++i) {
        const double low = coarse.lower_bounds()[i], high = coarse.upper_bounds()[i];
        x[i] = i < coordinates
                   ? std::clamp(x[i] + 0.1 * (high - low) * (random.uniform() - 0.5), low, high)
                   : random.uniform(low, high);
    }
    return x;
}

// Largest distance between the two curves over 2001 parameters.
double curve_distance(const PathModel& coarse, const std::vector<double>& xc, const PathModel& fine,
                      const std::vector<double>& xf) {
    NurbsCurve a = coarse.make_curve();
    NurbsCurve b = fine.make_curve();
    coarse.build(xc.data(), a);
    fine.build(xf.data(), b);
    double worst = 0.0;
    for (int k = 0; k <= 2000; ++k) {
        const double u = k / 2000.0;
        worst = std::max(worst, (a.point(u) - b.point(u)).norm());
    }
    return worst;
}

TEST(PathRefinement, RefinedCurveIsTheCoarseCurve) {
    for (const auto& [from, to] : std::vector<std::pair<int, int>>{{8, 16}, {8, 32}, {16, 32}}) {
        const PathModel coarse(with_points(from));
        const PathModel fine(with_points(to));
        PathRefinement refinement(coarse, fine);
        EXPECT_EQ(coarse.imposed_parameters(), fine.imposed_parameters());  // orientation too
        for (std::uint64_t seed = 1; seed <= 5; ++seed) {
            const std::vector<double> xc = random_coarse_x(coarse, seed);
            std::vector<double> xf(fine.dimension());
            refinement.refine(xc.data(), xf.data());
            for (int i = 0; i < fine.dimension(); ++i) {
                ASSERT_GT(xf[i], fine.lower_bounds()[i]) << "clamped: not an exact test";
                ASSERT_LT(xf[i], fine.upper_bounds()[i]) << "clamped: not an exact test";
            }
            EXPECT_LT(curve_distance(coarse, xc, fine, xf), 1e-12) << from << " -> " << to;
            // A different coarse curve is far from it: the comparison can fail.
            const std::vector<double> other = random_coarse_x(coarse, seed + 100);
            EXPECT_GT(curve_distance(coarse, other, fine, xf), 1e-3);
        }
    }
}

TEST(PathRefinement, FindsOnlyNestedLayouts) {
    EXPECT_TRUE(layouts_nest(with_points(8), with_points(16)));
    EXPECT_TRUE(layouts_nest(with_points(4), with_points(32)));
    EXPECT_FALSE(layouts_nest(with_points(8), with_points(12)));  // 8 spans do not divide 12
    EXPECT_FALSE(layouts_nest(with_points(16), with_points(8)));
    EXPECT_FALSE(layouts_nest(with_points(7), with_points(14)));  // via at u = 3/7, resp. 1/2
    EXPECT_EQ(nested_coarse_layout(with_points(32), 8), 8);
    EXPECT_EQ(nested_coarse_layout(with_points(12), 8), 6);
    EXPECT_EQ(nested_coarse_layout(with_points(16), 15), 8);
    EXPECT_EQ(nested_coarse_layout(with_points(8), 8), 4);
    EXPECT_THROW(PathRefinement(PathModel(with_points(8)), PathModel(with_points(12))), Error);
}

// A cheap stand-in for the trajectory cost: squared distance to a smooth target path.
CostBreakdown synthetic(const std::vector<double>& x) {
    CostBreakdown b;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double d = x[i] - (0.9 + 0.2 * std::sin(0.3 * static_cast<double>(i)));
        b.total += d * d;
    }
    b.feasible = true;
    return b;
}

PlanSessionSpec rich_spec(const std::string& algorithm, int points, std::uint64_t evaluations) {
    const PathModel path(with_points(points));
    PlanSessionSpec spec;
    spec.algorithm = algorithm;
    spec.seed = 7;
    spec.budget.max_evaluations = evaluations;
    spec.bounds = search_bounds(path);
    const Eigen::VectorXd guess = path.initial_guess();
    spec.initial_guess.assign(guess.data(), guess.data() + guess.size());
    spec.has_path = true;
    spec.path = path.spec();
    return spec;
}

// Runs to the end, telling each batch in two halves; with `restore_at` > 0, serializes and
// restores the session once, in the middle of the first batch after restore_at evaluations.
// `batches`: for every iteration, the evaluations before it and its size.
std::unique_ptr<PlanSession> run(
    const PlanSessionSpec& spec, int restore_at = 0,
    std::vector<std::vector<double>>* first_batch = nullptr,
    std::vector<std::pair<std::uint64_t, std::size_t>>* batches = nullptr) {
    auto session = std::make_unique<PlanSession>(spec);
    bool restored = false;
    while (!session->stopped()) {
        std::vector<Candidate> pending = session->pending();
        if (first_batch != nullptr && first_batch->empty()) {
            for (const Candidate& c : pending)
                first_batch->push_back(c.x);
        }
        if (batches != nullptr && pending.size() == session->iteration_candidates().size()) {
            batches->push_back({session->evaluations(), pending.size()});
        }
        const std::size_t half = std::max<std::size_t>(1, pending.size() / 2);
        pending.resize(std::min(pending.size(), half));
        std::vector<std::uint64_t> ids;
        std::vector<CostBreakdown> results;
        for (const Candidate& c : pending) {
            EXPECT_EQ(c.x.size(), spec.bounds.dimension());
            ids.push_back(c.id);
            results.push_back(synthetic(c.x));
        }
        session->tell(ids, results, 0.0);
        const bool mid_batch = !session->stopped() &&
                               session->pending().size() < session->iteration_candidates().size();
        if (restore_at > 0 && !restored && mid_batch &&
            session->evaluations() >= static_cast<std::uint64_t>(restore_at)) {
            session = PlanSession::restore(session->serialize());
            restored = true;
        }
    }
    EXPECT_EQ(restored, restore_at > 0);
    return session;
}

double parameter_of(const Optimizer& optimizer, const std::string& name) {
    for (const auto& [key, value] : optimizer.parameters())
        if (key == name)
            return value;
    return NAN;
}

TEST(CoarseToFine, RunsACoarseStageOnlyOnARichPath) {
    const PathSpec rich = with_points(32), plain = with_points(8);
    EXPECT_EQ(coarse_stage_control_points(&rich, {}, Budget{4000}), 8);
    EXPECT_EQ(coarse_stage_control_points(&plain, {}, Budget{4000}), 0);
    EXPECT_EQ(coarse_stage_control_points(&rich, {{"coarse_control_points", 0}}, Budget{4000}), 0);
    EXPECT_EQ(coarse_stage_control_points(&rich, {{"coarse_control_points", 16}}, Budget{4000}),
              16);
    EXPECT_EQ(coarse_stage_control_points(&rich, {}, Budget{}), 0);  // no max_evaluations
    EXPECT_EQ(coarse_stage_control_points(nullptr, {}, Budget{4000}), 0);
    EXPECT_THROW(coarse_stage_control_points(nullptr, {{"coarse_fraction", 1.5}}, Budget{4000}),
                 Error);

    // 8 points: the engine alone, as before (no planner parameter in its list).
    const PlanSession plain_session(rich_spec("pso", 8, 4000));
    EXPECT_TRUE(std::isnan(parameter_of(plain_session.optimizer(), "coarse_control_points")));
    const PlanSession rich_session(rich_spec("pso", 32, 4000));
    EXPECT_EQ(parameter_of(rich_session.optimizer(), "coarse_control_points"), 8);
    EXPECT_EQ(parameter_of(rich_session.optimizer(), "coarse_fraction"), 0.5);
}

TEST(CoarseToFine, CoarseStageProposesRefinedCoarseCurvesThenTheFineStageTakesOver) {
    for (const std::string algorithm : {"pso", "cmaes"}) {
        SCOPED_TRACE(algorithm);
        std::vector<std::vector<double>> first;
        std::vector<std::pair<std::uint64_t, std::size_t>> batches;
        PlanSessionSpec spec = rich_spec(algorithm, 32, 3000);
        if (algorithm == "cmaes") {
            spec.parameters["lambda"] = 0;  // the engine's, per dimension (planner's: 42)
        }
        const std::unique_ptr<PlanSession> done = run(spec, 0, &first, &batches);
        // Candidate 0 is the coarse initial guess refined: the coarse polyline path, exactly.
        const PathModel coarse(with_points(8)), fine(with_points(32));
        PathRefinement refinement(coarse, fine);
        const Eigen::VectorXd guess = coarse.initial_guess();
        std::vector<double> expected(fine.dimension());
        refinement.refine(guess.data(), expected.data());
        EXPECT_EQ(first.front(), expected);
        const std::vector<double> coarse_guess(guess.data(), guess.data() + guess.size());
        EXPECT_LT(curve_distance(coarse, coarse_guess, fine, first.front()), 1e-12);
        EXPECT_LE(done->evaluations(), 3000u);
        EXPECT_GT(done->evaluations(), 2900u);
        if (algorithm == "cmaes") {
            // lambda 4 + floor(3 ln n): 14 for the coarse n = 33 (28 after an IPOP restart), 18
            // for the fine n = 129; the fine stage starts once the coarse half (1,500) is spent.
            ASSERT_FALSE(batches.empty());
            EXPECT_EQ(batches.front().second, 14u);
            const auto fine_start = std::find_if(batches.begin(), batches.end(),
                                                 [](const auto& b) { return b.second == 18; });
            ASSERT_NE(fine_start, batches.end());
            EXPECT_LE(fine_start->first, 1500u);
            EXPECT_GT(fine_start->first, 1500u - 28u);
        }
    }
}

TEST(CoarseToFine, SameSeedSameRunAndRestoreMidStageChangesNothing) {
    for (const std::string algorithm : {"ga", "pso", "sa", "cmaes"}) {
        SCOPED_TRACE(algorithm);
        const PlanSessionSpec spec = rich_spec(algorithm, 16, 2000);
        const std::unique_ptr<PlanSession> reference = run(spec);
        const std::unique_ptr<PlanSession> again = run(spec);
        EXPECT_EQ(again->optimizer().best().x, reference->optimizer().best().x);
        // Restores in the coarse stage (the first 1,000 evaluations), at its last batches and in
        // the fine stage.
        for (int restore_at : {300, 960, 1500}) {
            const std::unique_ptr<PlanSession> restored = run(spec, restore_at);
            EXPECT_EQ(restored->optimizer().best().x, reference->optimizer().best().x)
                << restore_at;
            EXPECT_EQ(restored->optimizer().best().cost, reference->optimizer().best().cost);
            EXPECT_EQ(restored->evaluations(), reference->evaluations());
            EXPECT_EQ(restored->optimizer().history().size(),
                      reference->optimizer().history().size());
        }
        PlanSessionSpec other = spec;
        other.seed = 8;
        EXPECT_NE(run(other)->optimizer().best().x, reference->optimizer().best().x);
    }
}

// Normalised spread of a batch: the root mean square distance of its points from their mean,
// per coordinate, in fractions of the box; and the mean itself.
std::pair<double, std::vector<double>> spread(const std::vector<Candidate>& batch,
                                              const Bounds& box) {
    const std::size_t n = box.lower.size();
    std::vector<double> mean(n, 0.0);
    for (const Candidate& c : batch)
        for (std::size_t d = 0; d < n; ++d)
            mean[d] += c.x[d] / static_cast<double>(batch.size());
    double sum = 0.0;
    for (const Candidate& c : batch)
        for (std::size_t d = 0; d < n; ++d) {
            const double u = (c.x[d] - mean[d]) / (box.upper[d] - box.lower[d]);
            sum += u * u;
        }
    return {std::sqrt(sum / static_cast<double>(batch.size() * n)), mean};
}

// CMA-ES's fine stage continues the coarse run's distribution (fine_warm_start 1, the default):
// its first batch lies around the last coarse batch, spread like it, where a fresh engine
// (fine_warm_start 0) samples with fine_sigma0 (0.05 of the range) around the best point.
TEST(CoarseToFine, CmaFineStageContinuesTheCoarseDistribution) {
    const PlanSessionSpec spec = rich_spec("cmaes", 16, 6000);
    for (double warm : {1.0, 0.0}) {
        SCOPED_TRACE(warm);
        std::unique_ptr<Optimizer> engine =
            make_plan_optimizer("cmaes", spec.bounds, 7, {{"fine_warm_start", warm}, {"lambda", 0}},
                                spec.budget, &spec.path);
        std::vector<Candidate> last_coarse, first_fine;
        while (first_fine.empty()) {
            const std::vector<Candidate> batch = engine->ask();
            (batch.size() == 14 ? last_coarse : first_fine) = batch;
            std::vector<std::uint64_t> ids;
            std::vector<double> costs;
            for (const Candidate& c : batch) {
                ids.push_back(c.id);
                costs.push_back(synthetic(c.x).total);
            }
            engine->tell(ids, costs);
        }
        ASSERT_EQ(first_fine.size(), 16u);        // 4 + floor(3 ln 65)
        EXPECT_GT(engine->evaluations(), 3000u);  // the coarse half, then this batch
        const auto [coarse_spread, coarse_mean] = spread(last_coarse, spec.bounds);
        const auto [fine_spread, fine_mean] = spread(first_fine, spec.bounds);
        const auto distance =
            spread({Candidate{0, coarse_mean}, Candidate{1, fine_mean}}, spec.bounds).first;
        EXPECT_LT(coarse_spread, 0.01);  // measured 0.0078
        if (warm == 1.0) {
            EXPECT_GT(fine_spread, 0.5 * coarse_spread);
            EXPECT_LT(fine_spread, 2.0 * coarse_spread);
            EXPECT_LT(distance, coarse_spread);
        } else {
            EXPECT_GT(fine_spread, 0.03);
            EXPECT_LT(fine_spread, 0.06);
        }
    }
}

// On the real cost: plan() with a rich path finishes within its budget, with the fine dimension.
TEST(CoarseToFine, PlannerUsesItOnARichScenario) {
    Scenario scenario = two_obstacles();
    scenario.path.free_control_points = 16;
    const CostModel model(scenario);
    PlanOptions options;
    options.algorithm = "pso";
    options.budget.max_evaluations = 1200;
    const PlanResult result = plan(model, options);
    EXPECT_EQ(result.x.size(), static_cast<std::size_t>(model.dimension()));
    EXPECT_LE(result.evaluations, 1200u);
    EXPECT_EQ(result.best_cost, result.cost.total);
    bool listed = false;
    for (const auto& [name, value] : result.parameters)
        listed = listed || (name == "coarse_control_points" && value == 8);
    EXPECT_TRUE(listed);
}

}  // namespace
