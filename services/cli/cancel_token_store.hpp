#pragma once
// Where `trajswarm plan` keeps the cancel token of each request it submitted (one file per
// request, readable by its user only) so that `trajswarm cancel ID`, another process and another
// DDS participant, can prove it may cancel (protocol/cancel_token.hpp).
#include <optional>
#include <string>

namespace trajswarm::cli {

// $TRAJSWARM_TOKEN_DIR, else $XDG_RUNTIME_DIR/trajswarm/cancel-tokens, else
// $HOME/.local/state/trajswarm/cancel-tokens, else /tmp/trajswarm-UID/cancel-tokens.
std::string cancel_token_dir();

// Writes the token (mode 0600, its directory 0700). Throws Error with the path on failure.
void store_cancel_token(const std::string& request_id, const std::string& token);
// The stored token of the request, if there is one.
std::optional<std::string> load_cancel_token(const std::string& request_id);
// Removes it (the request has ended); a missing file is fine.
void remove_cancel_token(const std::string& request_id);

}  // namespace trajswarm::cli
