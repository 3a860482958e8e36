#include "protocol/cancel_token.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <array>

#include "trajswarm/core/error.hpp"

namespace trajswarm::coordinator {
namespace {

std::string to_hex(const unsigned char* bytes, std::size_t size) {
    static const char kHex[] = "0123456789abcdef";
    std::string text;
    text.reserve(2 * size);
    for (std::size_t i = 0; i < size; ++i) {
        text += kHex[bytes[i] >> 4];
        text += kHex[bytes[i] & 0xf];
    }
    return text;
}

}  // namespace

std::string make_cancel_token() {
    std::array<unsigned char, 32> secret{};
    if (RAND_bytes(secret.data(), static_cast<int>(secret.size())) != 1) {
        throw Error("cancel token: the system's random generator failed");
    }
    return to_hex(secret.data(), secret.size());
}

std::string cancel_token_digest(const std::string& token) {
    std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
    unsigned int size = 0;
    if (EVP_Digest(token.data(), token.size(), digest.data(), &size, EVP_sha256(), nullptr) != 1) {
        throw Error("cancel token: SHA-256 failed");
    }
    return to_hex(digest.data(), size);
}

bool cancel_token_matches(const std::string& token, const std::string& digest) {
    if (digest.empty() || token.empty()) {
        return false;
    }
    const std::string actual = cancel_token_digest(token);
    return actual.size() == digest.size() &&
           CRYPTO_memcmp(actual.data(), digest.data(), actual.size()) == 0;
}

}  // namespace trajswarm::coordinator
