// A worker that only sends heartbeats: it announces itself like `trajswarm worker` but has no
// CandidateBatch reader, so it never hears a batch. Stands for a worker whose readers never
// matched (seen once with a replacement worker), to test that the coordinator stops waiting
// on it. Runs until SIGINT/SIGTERM.
//   silent_worker --domain D --profile FILE.xml --name ID
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/writer.hpp"

namespace {
volatile std::sig_atomic_t stop_requested = 0;
void on_signal(int) {
    stop_requested = 1;
}
}  // namespace

int main(int argc, char** argv) {
    trajswarm::dds::DdsSettings settings;
    std::string name = "silent";
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string option = argv[i];
        if (option == "--domain") {
            settings.domain = std::atoi(argv[i + 1]);
        } else if (option == "--profile") {
            settings.profile_path = argv[i + 1];
        } else if (option == "--name") {
            name = argv[i + 1];
        } else {
            std::fprintf(stderr, "silent_worker: unknown option %s\n", argv[i]);
            return 64;
        }
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    auto participant = trajswarm::dds::make_participant(settings, "silent worker " + name);
    trajswarm::dds::Writer<trajswarm_idl::WorkerStatus> status(participant);
    std::fprintf(stderr, "silent worker '%s' started\n", name.c_str());
    for (std::uint64_t seq = 1; !stop_requested; ++seq) {
        trajswarm_idl::WorkerStatus s;
        s.worker_id(name);
        s.threads(1);
        s.load(0.0);
        s.state("idle");
        s.heartbeat_seq(seq);
        status.write(s);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    trajswarm_idl::WorkerStatus s;
    s.worker_id(name);
    s.state("stopping");
    status.write(s);
    return 0;
}
