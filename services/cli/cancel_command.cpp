#include "cancel_command.hpp"

#include <chrono>
#include <iostream>
#include <memory>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cancel_token_store.hpp"
#include "cli_common.hpp"
#include "plan_client.hpp"
#include "protocol/wire.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/writer.hpp"

namespace trajswarm::cli {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct CancelArguments {
    DdsOptions dds;
    std::string request_id;
    std::string token;  // empty: the one `trajswarm plan` stored for the request
    double wait = 10.0;
};

int run_cancel(const CancelArguments& a) {
    if (a.request_id.empty()) {
        throw UsageError("cancel: the request id must not be empty");
    }
    if (!(a.wait > 0)) {
        throw UsageError("--wait: must be positive");
    }
    dds_settings(a.dds);  // a bad --domain or TRAJSWARM_DOMAIN is the first thing to say
    std::string token = a.token;
    if (token.empty()) {
        token = load_cancel_token(a.request_id).value_or("");
    }
    if (token.empty()) {
        throw UsageError("cancel: no cancel token for request '" + a.request_id + "' in " +
                         cancel_token_dir() +
                         ". The coordinator takes a cancel only from the client that submitted "
                         "the request or with the request's token: run `trajswarm cancel` as the "
                         "user and on the host that ran `trajswarm plan` while it runs, or pass "
                         "--token (the file's content)");
    }
    auto participant = make_cli_participant(a.dds, "cancel");
    dds::Reader<trajswarm_idl::PlanStatus> statuses(participant);
    dds::Writer<trajswarm_idl::CancelRequest> cancels(participant);
    trajswarm_idl::CancelRequest cancel;
    cancel.request_id(a.request_id);
    cancel.client_id(fresh_id("cancel"));
    cancel.cancel_token(token);
    cancels.write(cancel);

    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(a.wait));
    int code = 1;
    trajswarm_idl::PlanStatus last;
    bool seen = false;
    while (Clock::now() < deadline) {
        const auto status = statuses.take(milliseconds(100));
        if (!status || status->request_id() != a.request_id) {
            continue;
        }
        // Another client's rejected duplicate of this id says nothing about the request.
        if (coordinator::is_duplicate_rejection(*status)) {
            continue;
        }
        last = *status;
        seen = true;
        if (coordinator::is_terminal(status->state())) {
            code = 0;
            break;
        }
    }
    nlohmann::ordered_json out;
    out["request_id"] = a.request_id;
    out["state"] = seen ? coordinator::state_name(last.state()) : nullptr;
    out["reason"] = seen ? last.reason() : std::string("no status received");
    out["iteration"] = last.iteration();
    out["evaluations"] = last.evaluations();
    std::cout << out.dump() << "\n";
    if (code != 0) {
        spdlog::error("cancel: request '{}' did not end within {} s", a.request_id, a.wait);
    }
    cancels.wait_for_acknowledgments(milliseconds(1000));
    return code;
}

}  // namespace

void add_cancel_command(CLI::App& app, std::function<int()>& action) {
    auto a = std::make_shared<CancelArguments>();
    CLI::App* sub = app.add_subcommand("cancel", "stop a running plan request");
    sub->add_option("id", a->request_id, "request id (as printed by `trajswarm plan`)")->required();
    sub->add_option("--wait", a->wait, "seconds to wait for the request to end")
        ->capture_default_str();
    sub->add_option("--token", a->token,
                    "the request's cancel token (default: the one `trajswarm plan` keeps in "
                    "$TRAJSWARM_TOKEN_DIR, $XDG_RUNTIME_DIR/trajswarm/cancel-tokens or "
                    "~/.local/state/trajswarm/cancel-tokens)");
    add_dds_options(*sub, a->dds);
    sub->callback([a, &action] { action = [a] { return run_cancel(*a); }; });
}

}  // namespace trajswarm::cli
