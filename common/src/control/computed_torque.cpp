#include "trajswarm/control/computed_torque.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "trajswarm/core/error.hpp"
#include "trajswarm/optim/algorithms/genetic_algorithm.hpp"
#include "trajswarm/core/random.hpp"

namespace trajswarm {
namespace {

Payload scaled_payload(const Payload& payload, double factor) {
    Payload p = payload;
    p.mass *= factor;
    p.inertia *= factor;
    return p;
}

double percent_factor(double percent) {
    return 1.0 + percent / 100.0;
}

void require_finite(double v, const std::string& what) {
    if (!std::isfinite(v))
        throw Error(what + " must be finite");
}

}  // namespace

DesiredTrajectory::DesiredTrajectory(std::vector<TrajectoryRow> rows) : rows_(std::move(rows)) {
    if (rows_.size() < 2)
        throw Error("desired trajectory: at least 2 rows are needed, got " +
                    std::to_string(rows_.size()));
    for (std::size_t r = 0; r < rows_.size(); ++r) {
        const TrajectoryRow& row = rows_[r];
        bool finite = std::isfinite(row.t);
        for (int j = 0; j < 6; ++j)
            finite = finite && std::isfinite(row.q[j]) && std::isfinite(row.qd[j]) &&
                     std::isfinite(row.qdd[j]);
        if (!finite)
            throw Error("desired trajectory: row " + std::to_string(r + 1) + " is not finite");
        if (r > 0 && !(row.t > rows_[r - 1].t))
            throw Error("desired trajectory: times must increase strictly (row " +
                        std::to_string(r + 1) + ")");
    }
}

void DesiredTrajectory::sample(double t, double* q, double* qd, double* qdd) const {
    if (t <= rows_.front().t || t >= rows_.back().t) {
        const bool hold = t > rows_.back().t;
        const TrajectoryRow& end = t <= rows_.front().t ? rows_.front() : rows_.back();
        for (int j = 0; j < 6; ++j) {
            q[j] = end.q[j];
            qd[j] = hold ? 0.0 : end.qd[j];
            qdd[j] = hold ? 0.0 : end.qdd[j];
        }
        return;
    }
    // Segment k with rows_[k].t <= t < rows_[k + 1].t.
    const auto after = std::upper_bound(rows_.begin(), rows_.end(), t,
                                        [](double v, const TrajectoryRow& r) { return v < r.t; });
    const std::size_t k = static_cast<std::size_t>(after - rows_.begin()) - 1;
    const TrajectoryRow& a = rows_[k];
    const TrajectoryRow& b = rows_[k + 1];
    const double h = b.t - a.t;
    const double s = (t - a.t) / h, s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
    // Quintic Hermite basis on [0, 1] and its first two derivatives.
    const double h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5, d0 = -30 * s2 + 60 * s3 - 30 * s4,
                 e0 = -60 * s + 180 * s2 - 120 * s3;
    const double h1 = s - 6 * s3 + 8 * s4 - 3 * s5, d1 = 1 - 18 * s2 + 32 * s3 - 15 * s4,
                 e1 = -36 * s + 96 * s2 - 60 * s3;
    const double h2 = 0.5 * (s2 - 3 * s3 + 3 * s4 - s5),
                 d2 = 0.5 * (2 * s - 9 * s2 + 12 * s3 - 5 * s4),
                 e2 = 0.5 * (2 - 18 * s + 36 * s2 - 20 * s3);
    const double h3 = 0.5 * (s3 - 2 * s4 + s5), d3 = 0.5 * (3 * s2 - 8 * s3 + 5 * s4),
                 e3 = 0.5 * (6 * s - 24 * s2 + 20 * s3);
    const double h4 = -4 * s3 + 7 * s4 - 3 * s5, d4 = -12 * s2 + 28 * s3 - 15 * s4,
                 e4 = -24 * s + 84 * s2 - 60 * s3;
    const double h5 = 10 * s3 - 15 * s4 + 6 * s5, d5 = 30 * s2 - 60 * s3 + 30 * s4,
                 e5 = 60 * s - 180 * s2 + 120 * s3;
    for (int j = 0; j < 6; ++j) {
        const double p0 = a.q[j], v0 = h * a.qd[j], a0 = h * h * a.qdd[j];
        const double p1 = b.q[j], v1 = h * b.qd[j], a1 = h * h * b.qdd[j];
        q[j] = h0 * p0 + h1 * v0 + h2 * a0 + h3 * a1 + h4 * v1 + h5 * p1;
        qd[j] = (d0 * p0 + d1 * v0 + d2 * a0 + d3 * a1 + d4 * v1 + d5 * p1) / h;
        qdd[j] = (e0 * p0 + e1 * v0 + e2 * a0 + e3 * a1 + e4 * v1 + e5 * p1) / (h * h);
    }
}

void validate_gains(const Gains& gains, int dof) {
    if (static_cast<int>(gains.kp.size()) != dof || static_cast<int>(gains.kv.size()) != dof) {
        throw Error("gains: expected " + std::to_string(dof) + " kp and " + std::to_string(dof) +
                    " kv values, got " + std::to_string(gains.kp.size()) + " and " +
                    std::to_string(gains.kv.size()));
    }
    for (int j = 0; j < dof; ++j) {
        for (const auto& [name, v] : {std::pair<const char*, double>{"kp", gains.kp[j]},
                                      std::pair<const char*, double>{"kv", gains.kv[j]}}) {
            if (!std::isfinite(v) || !(v > 0)) {
                throw Error(std::string("gains: ") + name + " of joint " + std::to_string(j + 1) +
                            " must be positive and finite (got " + std::to_string(v) + ")");
            }
        }
    }
}

Gains critically_damped_gains(int dof, double natural_frequency, double damping) {
    Gains g;
    g.kp.assign(dof, natural_frequency * natural_frequency);
    g.kv.assign(dof, 2.0 * damping * natural_frequency);
    return g;
}

const char* to_string(TrackingCriterion criterion) {
    return criterion == TrackingCriterion::itae ? "itae" : "ise";
}

TrackingCriterion parse_tracking_criterion(const std::string& name) {
    if (name == "itae")
        return TrackingCriterion::itae;
    if (name == "ise")
        return TrackingCriterion::ise;
    throw Error("criterion: '" + name + "' is neither 'itae' nor 'ise'");
}

void validate_tracking_options(const TrackingOptions& o) {
    require_finite(o.rate_hz, "rate");
    if (o.rate_hz < 1000.0)
        throw Error("rate: the simulation runs at 1 kHz or finer (got " +
                    std::to_string(o.rate_hz) + " Hz)");
    require_finite(o.payload_error_percent, "payload error");
    require_finite(o.inertia_error_percent, "inertia error");
    if (!(o.payload_error_percent > -100.0) || !(o.inertia_error_percent > -100.0))
        throw Error("model errors must be above -100 %");
    require_finite(o.noise_q_rad, "joint angle noise");
    require_finite(o.noise_qd_rad_s, "joint velocity noise");
    if (o.noise_q_rad < 0 || o.noise_qd_rad_s < 0)
        throw Error("sensor noise standard deviations must be >= 0");
    require_finite(o.settle_s, "settle time");
    if (o.settle_s < 0 || o.settle_s > 60)
        throw Error("settle time must be in [0, 60] s");
}

TrackingSimulation::TrackingSimulation(const RobotModel& robot, const Payload& payload,
                                       DesiredTrajectory desired, const TrackingOptions& options)
    : plant_(robot, payload),
      controller_(robot, scaled_payload(payload, percent_factor(options.payload_error_percent)),
                  percent_factor(options.inertia_error_percent)),
      desired_(std::move(desired)),
      options_(options) {
    validate_tracking_options(options);
    if (plant_.dof() != 6)
        throw Error("tracking: the trajectory has 6 joints, the robot " +
                    std::to_string(plant_.dof()));
    if (!plant_.has_torque_limits())
        throw Error(
            "tracking: the robot needs a torque limit on every joint "
            "(`torque_limits:` in its limits file)");
}

TrackingRun TrackingSimulation::run(const Gains& gains, bool record) const {
    const int n = dof();
    validate_gains(gains, n);
    DynamicsData plant_data(plant_), controller_data(controller_);
    Random rng(options_.seed);
    // The motion's steps end exactly at its last row (a step no longer than 1 / rate_hz), so
    // that no RK4 step straddles the end, where the desired acceleration jumps to the hold's 0.
    const double nominal_dt = 1.0 / options_.rate_hz;
    const double t0 = desired_.start_time();
    const double t_end = desired_.end_time();
    const int moving_steps =
        std::max(1, static_cast<int>(std::ceil((t_end - t0) / nominal_dt - 1e-9)));
    const double moving_dt = (t_end - t0) / moving_steps;
    const int steps =
        moving_steps + static_cast<int>(std::ceil(options_.settle_s / nominal_dt - 1e-9));
    bool holding = false;
    const std::vector<double>& limits = plant_.torque_limits();

    using Vector = Eigen::Matrix<double, 12, 1>;
    std::array<double, 6> qd_des{}, qdd_des{}, q_des{}, qm{}, qdm{}, accel{}, tau{}, noise_q{},
        noise_qd{};
    double step_ratio = 0;
    bool step_saturated = false;
    // The closed loop's state derivative at time t; fills tau (applied) and the step's ratio.
    auto derivative = [&](double t, const Vector& x, Vector& dx) {
        desired_.sample(holding ? std::numeric_limits<double>::infinity() : std::min(t, t_end),
                        q_des.data(), qd_des.data(), qdd_des.data());
        for (int j = 0; j < n; ++j) {
            qm[j] = x(j) + noise_q[j];
            qdm[j] = x(6 + j) + noise_qd[j];
            accel[j] =
                qdd_des[j] + gains.kv[j] * (qd_des[j] - qdm[j]) + gains.kp[j] * (q_des[j] - qm[j]);
        }
        inverse_dynamics(controller_, qm.data(), qdm.data(), accel.data(), controller_data);
        step_ratio = 0;
        step_saturated = false;
        for (int j = 0; j < n; ++j) {
            const double commanded = controller_data.tau(j);
            step_ratio = std::max(step_ratio, std::abs(commanded) / limits[j]);
            tau[j] = std::clamp(commanded, -limits[j], limits[j]);
            step_saturated = step_saturated || tau[j] != commanded;
        }
        forward_dynamics(plant_, x.data(), x.data() + 6, tau.data(), plant_data);
        dx.head<6>() = x.tail<6>();
        dx.tail<6>() = plant_data.qdd;
    };

    TrackingRun run;
    TrackingMetrics& m = run.metrics;
    m.rms_error_per_joint.assign(n, 0.0);
    m.max_error_per_joint.assign(n, 0.0);
    m.peak_torque_ratio_per_joint.assign(n, 0.0);
    if (record)
        run.samples.reserve(steps + 1);

    Vector x;
    desired_.sample(t0, q_des.data(), qd_des.data(), qdd_des.data());
    for (int j = 0; j < n; ++j) {
        x(j) = q_des[j];
        x(6 + j) = qd_des[j];
    }
    Vector k1, k2, k3, k4;
    double squared_sum = 0;
    int saturated_steps = 0;
    for (int k = 0; k < steps; ++k) {
        holding = k >= moving_steps;
        const double dt = holding ? nominal_dt : moving_dt;
        const double t = holding ? t_end + (k - moving_steps) * nominal_dt : t0 + k * moving_dt;
        for (int j = 0; j < n; ++j) {
            noise_q[j] = options_.noise_q_rad * rng.normal();
            noise_qd[j] = options_.noise_qd_rad_s * rng.normal();
        }
        derivative(t, x, k1);
        // Metrics at the step's start: the true error and the torque applied over the first stage.
        double abs_sum = 0, sq_sum = 0;
        std::vector<double>* sample = nullptr;
        if (record) {
            run.samples.emplace_back(1 + 4 * n);
            sample = &run.samples.back();
            (*sample)[0] = t;
        }
        for (int j = 0; j < n; ++j) {
            const double e = q_des[j] - x(j);
            abs_sum += std::abs(e);
            sq_sum += e * e;
            m.rms_error_per_joint[j] += e * e;
            m.max_error_per_joint[j] = std::max(m.max_error_per_joint[j], std::abs(e));
            m.peak_torque_ratio_per_joint[j] = std::max(
                m.peak_torque_ratio_per_joint[j], std::abs(controller_data.tau(j)) / limits[j]);
            if (sample) {
                (*sample)[1 + j] = x(j);
                (*sample)[1 + n + j] = q_des[j];
                (*sample)[1 + 2 * n + j] = e;
                (*sample)[1 + 3 * n + j] = tau[j];
            }
        }
        m.max_torque_ratio = std::max(m.max_torque_ratio, step_ratio);
        saturated_steps += step_saturated ? 1 : 0;
        squared_sum += sq_sum;
        m.itae += (t - t0) * abs_sum * dt;
        m.ise += sq_sum * dt;
        derivative(t + 0.5 * dt, x + 0.5 * dt * k1, k2);
        m.max_torque_ratio = std::max(m.max_torque_ratio, step_ratio);
        derivative(t + 0.5 * dt, x + 0.5 * dt * k2, k3);
        m.max_torque_ratio = std::max(m.max_torque_ratio, step_ratio);
        derivative(t + dt, x + dt * k3, k4);
        m.max_torque_ratio = std::max(m.max_torque_ratio, step_ratio);
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        if (!x.allFinite())
            throw Error("tracking: the simulation diverged at t = " + std::to_string(t) + " s");
    }
    m.steps = steps;
    m.saturated_fraction = steps > 0 ? static_cast<double>(saturated_steps) / steps : 0.0;
    m.rms_error_rad = steps > 0 ? std::sqrt(squared_sum / (static_cast<double>(steps) * n)) : 0.0;
    m.max_error_rad = 0;
    for (int j = 0; j < n; ++j) {
        m.rms_error_per_joint[j] = steps > 0 ? std::sqrt(m.rms_error_per_joint[j] / steps) : 0.0;
        m.max_error_rad = std::max(m.max_error_rad, m.max_error_per_joint[j]);
    }
    m.criterion = options_.criterion == TrackingCriterion::itae ? m.itae : m.ise;
    return run;
}

double held_loop_spectral_radius(double kp, double kv, double dt) {
    // x = (e, e'), x_{k+1} = (A - B K) x_k with A = [1 dt; 0 1], B = [dt^2 / 2; dt], K = [kp kv].
    const double a = 1 - kp * dt * dt / 2, b = dt - kv * dt * dt / 2;
    const double c = -kp * dt, d = 1 - kv * dt;
    const double half_trace = 0.5 * (a + d), det = a * d - b * c;
    const double disc = half_trace * half_trace - det;
    if (disc >= 0) {
        const double root = std::sqrt(disc);
        return std::max(std::abs(half_trace + root), std::abs(half_trace - root));
    }
    return std::sqrt(det);
}

void validate_tuning_options(const TuningOptions& o) {
    if (o.population < 4 || o.population > 100000)
        throw Error("tuning: population must be in [4, 100000]");
    if (o.generations < 1 || o.generations > 100000)
        throw Error("tuning: generations must be in [1, 100000]");
    if (o.threads < 1 || o.threads > 1024)
        throw Error("tuning: threads must be in [1, 1024]");
    for (double v :
         {o.wn_min, o.wn_max, o.zeta_min, o.zeta_max, o.stability_margin, o.saturation_weight})
        require_finite(v, "tuning: every bound and weight");
    if (!(o.wn_min > 0 && o.wn_min <= o.wn_max))
        throw Error("tuning: need 0 < wn_min <= wn_max");
    if (!(o.zeta_min > 0 && o.zeta_min <= o.zeta_max))
        throw Error("tuning: need 0 < zeta_min <= zeta_max");
    if (!(o.stability_margin >= 0 && o.stability_margin < 1))
        throw Error("tuning: the stability margin must be in [0, 1)");
    if (o.saturation_weight < 0)
        throw Error("tuning: the saturation weight must be >= 0");
}

double tuning_cost(const TrackingMetrics& metrics, const Gains& gains, double dt,
                   const TuningOptions& options) {
    for (std::size_t j = 0; j < gains.kp.size(); ++j) {
        if (held_loop_spectral_radius(gains.kp[j], gains.kv[j], dt) >
            1.0 - options.stability_margin)
            return std::numeric_limits<double>::infinity();
    }
    return metrics.criterion * (1.0 + options.saturation_weight * metrics.saturated_fraction);
}

TuningResult tune_gains_ga(const TrackingSimulation& simulation, const Gains& baseline,
                           const TuningOptions& options) {
    validate_tuning_options(options);
    const int n = simulation.dof();
    validate_gains(baseline, n);
    const double dt = 1.0 / simulation.options().rate_hz;
    Bounds bounds;
    for (int j = 0; j < n; ++j) {
        bounds.lower.push_back(options.wn_min);
        bounds.upper.push_back(options.wn_max);
    }
    for (int j = 0; j < n; ++j) {
        bounds.lower.push_back(options.zeta_min);
        bounds.upper.push_back(options.zeta_max);
    }
    auto decode = [n](const std::vector<double>& x) {
        Gains g;
        for (int j = 0; j < n; ++j) {
            g.kp.push_back(x[j] * x[j]);
            g.kv.push_back(2.0 * x[n + j] * x[j]);
        }
        return g;
    };
    auto cost_of = [&](const Gains& g) {
        try {
            return tuning_cost(simulation.run(g, false).metrics, g, dt, options);
        } catch (const Error&) {  // a diverging candidate
            return std::numeric_limits<double>::infinity();
        }
    };
    std::vector<double> start(2 * n);
    for (int j = 0; j < n; ++j) {
        const double wn = std::sqrt(baseline.kp[j]);
        start[j] = std::clamp(wn, options.wn_min, options.wn_max);
        start[n + j] = std::clamp(baseline.kv[j] / (2.0 * wn), options.zeta_min, options.zeta_max);
    }
    GeneticAlgorithm ga(bounds, options.seed,
                        GeneticAlgorithm::parse_parameters(
                            {{"population", static_cast<double>(options.population)}}));
    ga.set_initial_guess(start);

    TuningResult result;
    result.baseline_cost = cost_of(baseline);
    std::vector<Candidate> batch;
    std::vector<double> costs;
    std::vector<std::uint64_t> ids;
    for (int generation = 0; generation < options.generations; ++generation) {
        ga.ask(batch);
        costs.assign(batch.size(), 0.0);
        std::atomic<std::size_t> next{0};
        auto work = [&] {
            for (std::size_t i = next++; i < batch.size(); i = next++)
                costs[i] = cost_of(decode(batch[i].x));
        };
        std::vector<std::thread> pool;
        for (int t = 1; t < options.threads; ++t)
            pool.emplace_back(work);
        work();
        for (std::thread& t : pool)
            t.join();
        ids.clear();
        for (const Candidate& c : batch)
            ids.push_back(c.id);
        ga.tell(ids, costs);
        ++result.generations;
    }
    result.gains = decode(ga.best().x);
    result.cost = ga.best().cost;
    result.evaluations = ga.evaluations() + 1;
    return result;
}

}  // namespace trajswarm
