#pragma once
// Which DDS participant speaks for each request a client follows: the first that published a
// status for it; another takes over only once that one has been silent for a while (a restarted
// coordinator is a new participant). Anything else about the request is ignored: a participant
// that forges statuses, progress or trajectories for other clients' requests is not believed.
#include <chrono>
#include <cstdint>
#include <map>
#include <string>

#include "trajswarm/dds/reader.hpp"

namespace trajswarm::cli {

class RequestSenders {
  public:
    using Clock = std::chrono::steady_clock;

    // A coordinator refreshes an active request's status every 0.5 s.
    explicit RequestSenders(double takeover_seconds = 3.0) : takeover_seconds_(takeover_seconds) {}

    enum class Verdict {
        kBound,    // from the participant that speaks for the request
        kUnbound,  // nobody speaks for it yet
        kForeign,  // from another participant
    };

    // A status for `id` from `sender`: true if it is to be believed (it binds `id` on first
    // contact, or takes over from a speaker silent for the takeover time).
    bool accept_status(const std::string& id, const dds::ParticipantId& sender,
                       Clock::time_point now) {
        auto [it, first] = speakers_.try_emplace(id, Speaker{sender, now});
        Speaker& speaker = it->second;
        if (!first && speaker.participant != sender) {
            if (std::chrono::duration<double>(now - speaker.heard).count() <= takeover_seconds_) {
                ++ignored_;
                return false;
            }
            speaker.participant = sender;
        }
        speaker.heard = now;
        return true;
    }

    // Progress or a trajectory for `id` from `sender`.
    Verdict check(const std::string& id, const dds::ParticipantId& sender) {
        const auto it = speakers_.find(id);
        if (it == speakers_.end())
            return Verdict::kUnbound;
        if (it->second.participant == sender)
            return Verdict::kBound;
        ++ignored_;
        return Verdict::kForeign;
    }

    // Samples ignored so far (statuses and checks from another participant).
    std::uint64_t ignored() const { return ignored_; }

  private:
    struct Speaker {
        dds::ParticipantId participant{};
        Clock::time_point heard;
    };
    double takeover_seconds_;
    std::map<std::string, Speaker> speakers_;
    std::uint64_t ignored_ = 0;
};

}  // namespace trajswarm::cli
