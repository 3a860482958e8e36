#pragma once
// Cancel tokens: who may cancel a request without being the participant that submitted it.
// The client draws a random secret, keeps it (cli/cancel_token_store.hpp) and sends only its
// SHA-256 with the request; every participant on the domain can read the request, but a cancel
// counts from another participant only if it carries the secret (docs/protocol.md, "Who may
// cancel"). Without DDS Security this is the one secret a client has: the cancel that carries it
// can be read by everyone too, but by then the request is over.
#include <string>

namespace trajswarm::coordinator {

// 32 random bytes from the operating system's generator, as 64 lowercase hex digits.
std::string make_cancel_token();

// Lowercase hex SHA-256 of `token` (64 digits).
std::string cancel_token_digest(const std::string& token);

// Whether `token` hashes to `digest`, compared in constant time. An empty digest matches nothing.
bool cancel_token_matches(const std::string& token, const std::string& digest);

}  // namespace trajswarm::coordinator
