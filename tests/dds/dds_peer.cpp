// Test peer process for the DDS tests.
//   dds_peer worker      --domain N [--profile F] [--participant-profile P] --batches B
//                        --candidates C --dimension D
//   dds_peer coordinator --domain N [--profile F] [--participant-profile P] [--batches B]
//                        [--burst M]   (starts "dds_peer worker" itself; prints round trips)
//   dds_peer probe       --domain N --profile F --participant-profile P [--seconds S]
//       A deliberately non-loopback participant, the positive control of the loopback test.
//       Refuses to run unless its network namespace holds only lo and the test's veth pair.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <thread>

#include "exchange.hpp"
#include "socket_audit.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/writer.hpp"

using namespace trajswarm::dds;

namespace {

std::map<std::string, std::string> parse_options(int argc, char** argv) {
    std::map<std::string, std::string> options;
    for (int i = 2; i + 1 < argc; i += 2) {
        std::string name = argv[i];
        if (name.rfind("--", 0) != 0) {
            std::cerr << "dds_peer: unexpected argument " << name << "\n";
            std::exit(64);
        }
        options[name.substr(2)] = argv[i + 1];
    }
    return options;
}

DdsSettings settings_from(const std::map<std::string, std::string>& options) {
    DdsSettings settings;
    settings.domain = std::stoi(options.at("domain"));
    if (options.count("profile"))
        settings.profile_path = options.at("profile");
    if (options.count("participant-profile")) {
        settings.participant_profile = options.at("participant-profile");
    }
    return settings;
}

std::string value_or(const std::map<std::string, std::string>& options, const std::string& name,
                     const std::string& fallback) {
    const auto it = options.find(name);
    return it == options.end() ? fallback : it->second;
}

double percentile(std::vector<double> values, double fraction) {
    if (values.empty())
        return 0;
    std::sort(values.begin(), values.end());
    const auto index = static_cast<std::size_t>(fraction * static_cast<double>(values.size() - 1));
    return values[index];
}

std::string own_executable() {
    char path[4096];
    const ssize_t n = readlink("/proc/self/exe", path, sizeof(path) - 1);
    return n > 0 ? std::string(path, static_cast<std::size_t>(n)) : std::string();
}

int run_probe(const std::map<std::string, std::string>& options) {
    for (const auto& [name, packets] : test::non_loopback_tx_packets()) {
        (void)packets;
        if (name.rfind("tsveth", 0) != 0) {
            std::cerr << "dds_peer probe: interface " << name
                      << " present: not in the test's isolated namespace, refusing\n";
            return 6;
        }
    }
    DdsSettings settings = settings_from(options);
    settings.allow_non_loopback = true;
    auto participant = make_participant(settings, "netns_probe");
    Writer<trajswarm_idl::WorkerStatus> status(participant);
    trajswarm_idl::WorkerStatus sample;
    sample.worker_id("probe");
    status.write(sample);
    std::this_thread::sleep_for(
        std::chrono::duration<double>(std::stod(value_or(options, "seconds", "1.5"))));
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: dds_peer worker|coordinator|probe --domain N ...\n";
        return 64;
    }
    // A stuck peer must not outlive the test.
    alarm(90);
    const std::string role = argv[1];
    const auto options = parse_options(argc, argv);
    try {
        if (role == "worker") {
            return test::run_worker(
                settings_from(options), std::stoi(options.at("batches")),
                static_cast<std::uint32_t>(std::stoul(options.at("candidates"))),
                static_cast<std::uint32_t>(std::stoul(options.at("dimension"))));
        }
        if (role == "coordinator") {
            test::ExchangeOptions exchange;
            exchange.settings = settings_from(options);
            exchange.peer_path = own_executable();
            exchange.ping_pong_batches = std::stoi(value_or(options, "batches", "40"));
            exchange.burst_batches = std::stoi(value_or(options, "burst", "24"));
            const auto result = test::run_coordinator(exchange);
            for (const auto& error : result.errors)
                std::cerr << "coordinator: " << error << "\n";
            std::printf(
                "round trip 64x40 batch over %zu: p50 %.0f us, p90 %.0f us, max %.0f us; burst of "
                "%d in %.1f ms; %d loopback sockets\n",
                result.round_trip_us.size(), percentile(result.round_trip_us, 0.5),
                percentile(result.round_trip_us, 0.9), percentile(result.round_trip_us, 1.0),
                exchange.burst_batches, 1e3 * result.burst_seconds, result.loopback_sockets);
            return result.errors.empty() ? 0 : 1;
        }
        if (role == "probe")
            return run_probe(options);
    } catch (const std::exception& error) {
        std::cerr << "dds_peer " << role << ": " << error.what() << "\n";
        return 5;
    }
    std::cerr << "dds_peer: unknown role " << role << "\n";
    return 64;
}
