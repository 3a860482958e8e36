// Cancel tokens (services/protocol/cancel_token.*): SHA-256 against the FIPS 180-2 test vectors,
// fresh tokens that differ, a digest that matches only its own token, and the digest kept by a
// request's serialisation (checkpoints) and counted in its fingerprint (re-delivery).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "protocol/cancel_token.hpp"
#include "protocol/plan_request.hpp"
#include "trajswarm/core/byte_stream.hpp"

using namespace trajswarm;
using namespace trajswarm::coordinator;

TEST(CancelToken, DigestIsSha256OfTheStandardVectors) {
    EXPECT_EQ(cancel_token_digest("abc"),
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(cancel_token_digest(""),
              "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(cancel_token_digest("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(CancelToken, FreshTokensAreLongHexAndDistinct) {
    std::set<std::string> seen;
    for (int i = 0; i < 100; ++i) {
        const std::string token = make_cancel_token();
        ASSERT_EQ(token.size(), 64u);
        EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos) << token;
        EXPECT_TRUE(seen.insert(token).second) << "token drawn twice: " << token;
    }
}

TEST(CancelToken, ADigestMatchesOnlyItsToken) {
    const std::string token = make_cancel_token();
    const std::string digest = cancel_token_digest(token);
    EXPECT_TRUE(cancel_token_matches(token, digest));
    EXPECT_FALSE(cancel_token_matches(make_cancel_token(), digest));
    std::string near = token;
    near[63] = near[63] == '0' ? '1' : '0';
    EXPECT_FALSE(cancel_token_matches(near, digest));
    EXPECT_FALSE(cancel_token_matches(digest, digest));  // the public digest is not the secret
    EXPECT_FALSE(cancel_token_matches("", digest));
    EXPECT_FALSE(cancel_token_matches(token, ""));  // a request without a digest: none
    EXPECT_FALSE(cancel_token_matches("", ""));
}

TEST(CancelToken, TheDigestSurvivesSerialisationAndCountsInTheFingerprint) {
    PlanRequestData request;
    request.request_id = "r";
    request.client_id = "c";
    request.algorithm = "pso";
    request.cancel_token_digest = cancel_token_digest("secret");
    ByteWriter writer;
    write_request(writer, request);
    ByteReader reader(writer.bytes());
    EXPECT_EQ(read_request(reader).cancel_token_digest, request.cancel_token_digest);
    PlanRequestData other = request;
    other.cancel_token_digest = cancel_token_digest("another secret");
    EXPECT_NE(request_fingerprint(request), request_fingerprint(other));
}
