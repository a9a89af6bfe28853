// The one bearer check that REST and WebSocket share (RFC 6750 §2.1, constant-time compare).
#include "server/auth/bearer.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <string>

namespace pingpong::auth {
namespace {

const std::string kToken = "coach-token-0123456789";

Bearer check(std::string_view value) { return check_bearer(value, kToken); }

TEST(Bearer, NoHeaderIsNone) { EXPECT_EQ(check_bearer(std::nullopt, kToken), Bearer::kNone); }

TEST(Bearer, TheRightTokenIsRight) { EXPECT_EQ(check("Bearer " + kToken), Bearer::kRight); }

TEST(Bearer, TheSchemeIsCaseInsensitive) {
  EXPECT_EQ(check("bearer " + kToken), Bearer::kRight);
  EXPECT_EQ(check("BEARER " + kToken), Bearer::kRight);
  EXPECT_EQ(check("bEaReR " + kToken), Bearer::kRight);
}

TEST(Bearer, OneOrMoreSpacesAfterTheScheme) {
  EXPECT_EQ(check("Bearer   " + kToken), Bearer::kRight);
  EXPECT_EQ(check("Bearer" + kToken), Bearer::kMalformed);         // no space
  EXPECT_EQ(check("Bearer\t" + kToken), Bearer::kMalformed);       // 1*SP: a tab is not one
  EXPECT_EQ(check("  Bearer " + kToken + " \t"), Bearer::kRight);  // the field value's OWS
}

TEST(Bearer, TheTokenIsCaseSensitive) {
  std::string upper = kToken;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  EXPECT_EQ(check("Bearer " + upper), Bearer::kWrong);
}

TEST(Bearer, WrongPrefixAndLongerTokensAreWrong) {
  EXPECT_EQ(check("Bearer coach-token-0123456780"), Bearer::kWrong);                  // last byte
  EXPECT_EQ(check("Bearer Xoach-token-0123456789"), Bearer::kWrong);                  // first byte
  EXPECT_EQ(check("Bearer " + kToken.substr(0, kToken.size() - 1)), Bearer::kWrong);  // prefix
  EXPECT_EQ(check("Bearer c"), Bearer::kWrong);
  EXPECT_EQ(check("Bearer " + kToken + "0"), Bearer::kWrong);  // longer
  EXPECT_EQ(check("Bearer " + kToken + kToken), Bearer::kWrong);
}

TEST(Bearer, EmptyOrMalformedCredentials) {
  EXPECT_EQ(check(""), Bearer::kMalformed);
  EXPECT_EQ(check("Bearer"), Bearer::kMalformed);
  EXPECT_EQ(check("Bearer "), Bearer::kMalformed);
  EXPECT_EQ(check("Bearer    "), Bearer::kMalformed);
  EXPECT_EQ(check("Basic " + kToken), Bearer::kMalformed);
  EXPECT_EQ(check(kToken), Bearer::kMalformed);
  EXPECT_EQ(check("Bearer a b"), Bearer::kMalformed);   // a b64token has no space inside
  EXPECT_EQ(check("Bearer ab=c"), Bearer::kMalformed);  // '=' only at the end
  EXPECT_EQ(check("Bearer abc=="), Bearer::kWrong);
}

TEST(Bearer, NoCoachTokenConfiguredMatchesNothing) {
  EXPECT_EQ(check_bearer(std::string_view("Bearer x"), ""), Bearer::kWrong);
  EXPECT_FALSE(same_token("", ""));
}

TEST(SameToken, ComparesWholeStrings) {
  EXPECT_TRUE(same_token(kToken, kToken));
  EXPECT_FALSE(same_token("", kToken));
  EXPECT_FALSE(same_token(kToken.substr(0, 5), kToken));
  EXPECT_FALSE(same_token(kToken + "x", kToken));
  EXPECT_FALSE(same_token(std::string_view("coach-token-0123456789\0", 23), kToken));
  EXPECT_EQ(bearer_token("bearer  abc").value_or("?"), "abc");
  EXPECT_FALSE(bearer_token("Token abc").has_value());
}

}  // namespace
}  // namespace pingpong::auth
