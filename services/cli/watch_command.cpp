#include "watch_command.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "plan_client.hpp"
#include "protocol/wire.hpp"
#include "request_senders.hpp"
#include "support/shutdown_signal.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/problem/cost_breakdown_fields.hpp"

namespace trajswarm::cli {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using Json = nlohmann::ordered_json;

struct WatchArguments {
    DdsOptions dds;
    std::string request_id;  // empty: every request
    std::string format = "json";
};

Json number(double value) {
    return std::isfinite(value) ? Json(value) : Json();
}

// The breakdown as `watch` has always shown it: the fields of the list (cost_breakdown_fields.hpp)
// in its order, but the total (the message's cost) and uncertified_segments.
Json breakdown_json(const trajswarm_idl::CostBreakdown& wire) {
    Json j;
    const CostBreakdown breakdown = coordinator::from_wire(wire);
    visit_cost_breakdown_fields(breakdown, [&](const char* name, const auto& value) {
        const std::string field = name;
        if (field == "total" || field == "uncertified_segments")
            return;
        if constexpr (std::is_same_v<std::decay_t<decltype(value)>, double>)
            j[field] = number(value);
        else
            j[field] = value;
    });
    return j;
}

// The first fields of a progress or best-trajectory line.
template <typename Message>
Json running_json(const char* type, const Message& m) {
    Json j;
    j["type"] = type;
    j["request_id"] = m.request_id();
    j["iteration"] = m.iteration();
    j["evaluations"] = m.evaluations();
    return j;
}

Json status_json(const trajswarm_idl::PlanStatus& s) {
    Json j;
    j["type"] = "status";
    j["request_id"] = s.request_id();
    j["state"] = coordinator::state_name(s.state());
    j["reason"] = s.reason();
    j["client_id"] = s.client_id();
    j["iteration"] = s.iteration();
    j["evaluations"] = s.evaluations();
    if (s.has_summary()) {
        const trajswarm_idl::PlanSummary& m = s.summary();
        Json summary;
        summary["stop_reason"] = m.stop_reason();
        summary["best_cost"] = number(m.best_cost());
        summary["evaluations_to_first_feasible"] = m.evaluations_to_first_feasible();
        summary["wall_seconds"] = m.wall_seconds();
        summary["evaluation_seconds"] = m.evaluation_seconds();
        summary["worker_threads"] = m.worker_threads();
        summary["decision"] = m.decision();
        // The verdict on the exported rows (docs/cost.md); null when the coordinator did not run
        // it (a finished request rebuilt after a restart).
        summary["feasible"] = m.trajectory_checked() ? Json(m.trajectory_feasible()) : Json();
        summary["infeasible_reason"] = m.infeasible_reason();
        summary["exported_duration_s"] = m.exported_duration();
        j["summary"] = summary;
    }
    return j;
}

Json progress_json(const trajswarm_idl::Progress& p) {
    Json j = running_json("progress", p);
    j["best_cost"] = number(p.best_cost());
    j["feasible"] = p.best_breakdown().feasible();
    j["evaluations_per_second"] = p.evaluations_per_second();
    j["active_workers"] = p.active_workers();
    return j;
}

Json best_json(const trajswarm_idl::BestTrajectory& b) {
    Json j = running_json("best", b);
    j["cost"] = number(b.cost());
    j["breakdown"] = breakdown_json(b.breakdown());
    j["samples"] = b.times().size();
    j["duration"] = b.times().empty() ? Json() : Json(b.times().back());
    j["degree"] = b.degree();
    j["control_points"] = b.weights().size();
    j["decision"] = b.decision();
    // The timed joint samples, one row [q1..q6] (rad) per time, ready to plot; the tool path's
    // positions (m) alongside.
    j["times"] = b.times();
    const std::size_t rows = b.times().size();
    Json joints = Json::array();
    Json positions = Json::array();
    if (b.joints().size() == 6 * rows) {
        for (std::size_t i = 0; i < rows; ++i)
            joints.push_back(
                std::vector<double>(b.joints().begin() + 6 * i, b.joints().begin() + 6 * (i + 1)));
    }
    if (b.positions().size() == 3 * rows) {
        for (std::size_t i = 0; i < rows; ++i)
            positions.push_back(std::vector<double>(b.positions().begin() + 3 * i,
                                                    b.positions().begin() + 3 * (i + 1)));
    }
    j["joints"] = joints;
    j["positions"] = positions;
    return j;
}

// `--format text`: one line per request, "<id>  <state>  iteration N  best C  R eval/s  feasible".
// On a terminal the lines are rewritten in place; otherwise a request's line is printed when its
// state changes and at most once a second while it runs.
class TextDisplay {
  public:
    TextDisplay() : terminal_(isatty(STDOUT_FILENO) == 1) {}

    void status(const trajswarm_idl::PlanStatus& s) {
        Line& line = line_for(s.request_id());
        const std::string state = coordinator::state_name(s.state());
        const bool changed = state != line.state;
        line.state = state;
        line.iteration = s.iteration();
        line.evaluations = s.evaluations();
        if (s.has_summary()) {
            line.best_cost = s.summary().best_cost();
            line.stop_reason = s.summary().stop_reason();
            // At the end, feasible is the verdict on the exported rows, not the sampled cost's.
            if (s.summary().trajectory_checked())
                line.feasible = s.summary().trajectory_feasible();
        }
        if (!s.reason().empty())
            line.reason = s.reason();
        show(s.request_id(), changed);
    }

    void progress(const trajswarm_idl::Progress& p) {
        Line& line = line_for(p.request_id());
        line.iteration = p.iteration();
        line.evaluations = p.evaluations();
        line.best_cost = p.best_cost();
        line.feasible = p.best_breakdown().feasible();
        line.rate = p.evaluations_per_second();
        line.workers = p.active_workers();
        if (line.state.empty())
            line.state = "RUNNING";
        // A request's first progress line is always shown, later ones at most once a second.
        show(p.request_id(), !line.progress_shown);
        line.progress_shown = true;
    }

  private:
    struct Line {
        std::string state;
        std::uint64_t iteration = 0;
        std::uint64_t evaluations = 0;
        double best_cost = NAN;
        std::optional<bool> feasible;
        double rate = 0.0;
        std::uint32_t workers = 0;
        std::string stop_reason;
        std::string reason;
        bool progress_shown = false;
        Clock::time_point printed{};
    };

    Line& line_for(const std::string& id) {
        auto it = lines_.find(id);
        if (it == lines_.end()) {
            order_.push_back(id);
            it = lines_.emplace(id, Line{}).first;
        }
        return it->second;
    }

    static std::string text(const std::string& id, const Line& l) {
        char best[32] = "-";
        if (std::isfinite(l.best_cost))
            std::snprintf(best, sizeof best, "%.6g", l.best_cost);
        char buffer[256];
        std::snprintf(buffer, sizeof buffer,
                      "%s  %-9s  iteration %llu  evaluations %llu  best %s  %.0f eval/s  "
                      "feasible %s",
                      id.c_str(), l.state.c_str(), static_cast<unsigned long long>(l.iteration),
                      static_cast<unsigned long long>(l.evaluations), best, l.rate,
                      l.feasible ? (*l.feasible ? "yes" : "no") : "?");
        std::string out = buffer;
        if (!l.stop_reason.empty())
            out += "  (" + l.stop_reason + ")";
        else if (!l.reason.empty() && l.state != "RUNNING")
            out += "  (" + l.reason + ")";
        return out;
    }

    void show(const std::string& id, bool always) {
        Line& line = lines_.at(id);
        const auto now = Clock::now();
        if (terminal_) {
            // Move up over the block drawn last time and redraw every line.
            if (drawn_ > 0)
                std::cout << "\033[" << drawn_ << "A";
            for (const std::string& other : order_)
                std::cout << "\r\033[K" << text(other, lines_.at(other)) << "\n";
            drawn_ = order_.size();
            std::cout << std::flush;
        } else if (always || now - line.printed >= std::chrono::seconds(1)) {
            std::cout << text(id, line) << std::endl;
            line.printed = now;
        }
    }

    bool terminal_;
    std::map<std::string, Line> lines_;
    std::vector<std::string> order_;  // first seen first
    std::size_t drawn_ = 0;
};

void print(const Json& line) {
    std::cout << line.dump() << std::endl;  // one flushed line per update
}

int exit_code(trajswarm_idl::PlanState state) {
    if (state == trajswarm_idl::SUCCEEDED)
        return 0;
    return state == trajswarm_idl::REJECTED ? kUsageExitCode : 1;
}

int run_watch(const WatchArguments& a) {
    coordinator::ShutdownSignal shutdown;  // before DDS starts its threads
    auto participant = make_cli_participant(a.dds, "watch");
    dds::Reader<trajswarm_idl::PlanStatus> statuses(participant);
    dds::Reader<trajswarm_idl::Progress> progress(participant);
    dds::Reader<trajswarm_idl::BestTrajectory> bests(participant);
    auto wanted = [&](const std::string& id) { return a.request_id.empty() || id == a.request_id; };

    // The end of the watched request: its final best is written before the terminal status, but
    // on another topic, so it may arrive just after it.
    std::optional<trajswarm_idl::PlanStatus> ending;
    Clock::time_point ending_since;
    std::uint64_t best_evaluations = 0;
    bool best_seen = false;
    bool matched = false;
    // Each request's statuses, progress and bests are believed from one participant only (its
    // coordinator); a best that arrives before any status of its request waits for it.
    RequestSenders senders;
    std::map<std::pair<std::string, dds::ParticipantId>, trajswarm_idl::BestTrajectory> early_bests;
    constexpr std::size_t kMaxEarlyBests = 256;
    std::uint64_t reported_ignored = 0;
    const bool text = a.format == "text";
    TextDisplay display;
    auto show_status = [&](const trajswarm_idl::PlanStatus& s) {
        if (text)
            display.status(s);
        else
            print(status_json(s));
    };
    while (!shutdown.requested()) {
        if (!matched && statuses.matched_writers() > 0 && progress.matched_writers() > 0 &&
            bests.matched_writers() > 0) {
            matched = true;  // from now on no update of a running request is missed
            spdlog::info("watch: following a coordinator (domain {})", a.dds.domain);
        }
        auto show_best = [&](const trajswarm_idl::BestTrajectory& b) {
            if (!text)
                print(best_json(b));
            best_seen = true;
            best_evaluations = b.evaluations();
        };
        if (auto received = statuses.take_received(milliseconds(50))) {
            const trajswarm_idl::PlanStatus* s = &received->sample;
            const bool believed =
                wanted(s->request_id()) &&
                senders.accept_status(s->request_id(), received->sender, Clock::now());
            // A rejected duplicate of the id is shown but does not end the watched request.
            const bool ends = !a.request_id.empty() && coordinator::is_terminal(s->state()) &&
                              !coordinator::is_duplicate_rejection(*s);
            if (believed && !ends) {
                show_status(*s);
            } else if (believed && !ending) {
                ending = *s;
                ending_since = Clock::now();
            }
            if (believed) {
                const auto early = early_bests.find({s->request_id(), received->sender});
                if (early != early_bests.end()) {
                    show_best(early->second);
                    early_bests.erase(early);
                }
            }
        }
        for (auto& b : bests.take_all_received()) {
            if (!wanted(b.sample.request_id()))
                continue;
            switch (senders.check(b.sample.request_id(), b.sender)) {
                case RequestSenders::Verdict::kBound:
                    show_best(b.sample);
                    break;
                case RequestSenders::Verdict::kUnbound:
                    if (early_bests.size() < kMaxEarlyBests)
                        early_bests[{b.sample.request_id(), b.sender}] = std::move(b.sample);
                    break;
                case RequestSenders::Verdict::kForeign:
                    break;
            }
        }
        for (const auto& received : progress.take_all_received()) {
            const trajswarm_idl::Progress& p = received.sample;
            if (wanted(p.request_id()) &&
                senders.check(p.request_id(), received.sender) == RequestSenders::Verdict::kBound) {
                if (text)
                    display.progress(p);
                else
                    print(progress_json(p));
            }
        }
        if (senders.ignored() > reported_ignored && reported_ignored < 3) {
            reported_ignored = senders.ignored();
            spdlog::warn(
                "watch: ignored {} sample(s) about requests from another participant than "
                "the coordinator that answered for them",
                reported_ignored);
        }
        if (ending) {
            const bool has_decision =
                ending->has_summary() && !ending->summary().decision().empty();
            const bool best_final = best_seen && best_evaluations >= ending->evaluations();
            const double waited =
                std::chrono::duration<double>(Clock::now() - ending_since).count();
            if (!has_decision || best_final || waited > 3.0) {
                show_status(*ending);
                return exit_code(ending->state());
            }
        }
    }
    return 0;
}

}  // namespace

void add_watch_command(CLI::App& app, std::function<int()>& action) {
    auto a = std::make_shared<WatchArguments>();
    CLI::App* sub = app.add_subcommand(
        "watch", "print status, progress and best-trajectory updates as JSON lines (or text)");
    sub->add_option("--request", a->request_id, "only this request; exit when it ends");
    sub->add_option("--format", a->format,
                    "json: one JSON object per update (for programs); text: one progress line per "
                    "request (iteration, best cost, evaluations/s, feasible)")
        ->check(CLI::IsMember({"json", "text"}))
        ->capture_default_str();
    add_dds_options(*sub, a->dds);
    sub->callback([a, &action] { action = [a] { return run_watch(*a); }; });
}

}  // namespace trajswarm::cli
