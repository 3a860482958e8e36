#pragma once
// Computed-torque tracking of a sampled trajectory, simulated, and GA tuning of its gains.
//
// Control law (docs/dynamics.md): tau = M^(q)(qdd_d + Kv (qd_d - qd) + Kp (q_d - q))
// + C^(q, qd) qd + g^(q), evaluated with the controller's model (^: link masses and inertias and
// the payload off by the given percentages) on measured joints (true joints + Gaussian noise,
// drawn once per step from a seed), saturated at the torque limits, applied to the plant (the
// true model) integrated with fixed-step RK4. The law is evaluated at every RK4 stage (the
// controller is modelled in continuous time; only the noise is sampled at the step rate), so a
// perfect model without noise tracks to the integration error.
//
// Tuning: the project's GeneticAlgorithm (ask/tell, seeded) over a natural frequency wn_j and a
// damping ratio zeta_j per joint (Kp = wn^2, Kv = 2 zeta wn), minimising the criterion (ITAE or
// ISE over the run) times (1 + saturation_weight * fraction of steps with a saturated joint),
// subject to a stability margin: the nominal error loop e'' = -Kv e' - Kp e with the law held
// over one step (zero-order hold at the step rate) has spectral radius <= 1 - stability_margin.
#include <cstdint>
#include <string>
#include <vector>

#include "trajswarm/robot/dynamics.hpp"
#include "trajswarm/problem/trajectory_export.hpp"

namespace trajswarm {

// Rows (t, q, qd, qdd) as a function of time: quintic Hermite between rows (the rows' values at
// their times, the first row's before it); after the last row its q with zero velocity and
// acceleration (the arm held there).
class DesiredTrajectory {
  public:
    // Throws Error for fewer than 2 rows, non-finite values, or times not strictly increasing.
    explicit DesiredTrajectory(std::vector<TrajectoryRow> rows);
    void sample(double t, double* q, double* qd, double* qdd) const;
    double start_time() const { return rows_.front().t; }
    double end_time() const { return rows_.back().t; }
    const std::vector<TrajectoryRow>& rows() const { return rows_; }

  private:
    std::vector<TrajectoryRow> rows_;
};

struct Gains {
    std::vector<double> kp;  // 1/s^2 per joint, > 0
    std::vector<double> kv;  // 1/s per joint, > 0
};

// Throws Error naming the joint for a wrong count, NaN/inf, or a gain <= 0.
void validate_gains(const Gains& gains, int dof);
// Kp = wn^2, Kv = 2 zeta wn on every joint.
Gains critically_damped_gains(int dof, double natural_frequency, double damping = 1.0);

enum class TrackingCriterion { itae, ise };
const char* to_string(TrackingCriterion criterion);
// "itae" or "ise"; throws Error otherwise.
TrackingCriterion parse_tracking_criterion(const std::string& name);

struct TrackingOptions {
    double rate_hz = 1000.0;              // RK4 steps per second, >= 1000
    double payload_error_percent = 20.0;  // controller's payload mass and inertia: x (1 + p/100)
    double inertia_error_percent = 10.0;  // controller's link masses and inertias: x (1 + p/100)
    double noise_q_rad = 1e-4;            // standard deviation of the measured joint angles
    double noise_qd_rad_s = 1e-3;         // and of the measured joint velocities
    std::uint64_t seed = 1;               // of the noise
    double settle_s = 0.2;                // simulated time after the trajectory's end
    TrackingCriterion criterion = TrackingCriterion::itae;
};

// Throws Error naming the option (rate below 1 kHz, errors <= -100 %, negative noise, NaN...).
void validate_tracking_options(const TrackingOptions& options);

struct TrackingMetrics {
    double rms_error_rad = 0;       // over every step and joint, e = q_d - q (true joints)
    double max_error_rad = 0;       // max |e|
    double max_torque_ratio = 0;    // max |commanded tau_j| / limit_j, before saturation
    double saturated_fraction = 0;  // steps where some joint was saturated
    double itae = 0;                // integral of t * sum_j |e_j| dt (rad s^2), t from the start
    double ise = 0;                 // integral of sum_j e_j^2 dt (rad^2 s)
    double criterion = 0;           // itae or ise, as chosen
    std::vector<double> rms_error_per_joint, max_error_per_joint, peak_torque_ratio_per_joint;
    int steps = 0;
};

// One recorded step: t, q (dof), q_d (dof), e (dof), tau applied (dof).
struct TrackingRun {
    TrackingMetrics metrics;
    std::vector<std::vector<double>> samples;
};

class TrackingSimulation {
  public:
    // The plant is DynamicsModel(robot, payload); the controller's model the same with the
    // options' errors. The robot needs torque limits. Throws Error on bad options or payload.
    TrackingSimulation(const RobotModel& robot, const Payload& payload, DesiredTrajectory desired,
                       const TrackingOptions& options);

    // Thread-safe (allocates its own workspace). record: fill TrackingRun::samples.
    TrackingRun run(const Gains& gains, bool record) const;

    const DynamicsModel& plant() const { return plant_; }
    const DynamicsModel& controller() const { return controller_; }
    const DesiredTrajectory& desired() const { return desired_; }
    const TrackingOptions& options() const { return options_; }
    int dof() const { return plant_.dof(); }

  private:
    DynamicsModel plant_, controller_;
    DesiredTrajectory desired_;
    TrackingOptions options_;
};

// Spectral radius of the nominal error loop with u = -kp e - kv e' held over dt.
double held_loop_spectral_radius(double kp, double kv, double dt);

struct TuningOptions {
    int population = 24;
    int generations = 15;
    std::uint64_t seed = 1;
    int threads = 1;
    double wn_min = 2.0, wn_max = 60.0;     // rad/s
    double zeta_min = 0.5, zeta_max = 2.0;  // damping ratio bounds
    double stability_margin = 1e-3;
    double saturation_weight = 10.0;
};

void validate_tuning_options(const TuningOptions& options);

struct TuningResult {
    Gains gains;
    double cost = 0;           // tuning_cost of gains
    double baseline_cost = 0;  // tuning_cost of the baseline
    std::uint64_t evaluations = 0;
    int generations = 0;
};

// criterion * (1 + saturation_weight * saturated_fraction); +inf if some joint's held loop
// violates the stability margin.
double tuning_cost(const TrackingMetrics& metrics, const Gains& gains, double dt,
                   const TuningOptions& options);

// GA over (wn_j, zeta_j); the baseline (clamped into the bounds) is member 0 of the first
// generation, so with elitism the result is never worse than it on the cost.
TuningResult tune_gains_ga(const TrackingSimulation& simulation, const Gains& baseline,
                           const TuningOptions& options);

}  // namespace trajswarm
