#include "server/service/etag.hpp"

#include <cstdint>
#include <cstdio>

namespace pingpong::service {

namespace {

std::uint64_t fnv1a(const std::string& text, std::uint64_t hash) {
  constexpr std::uint64_t kPrime = 0x100000001b3ULL;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= kPrime;
  }
  return hash;
}

}  // namespace

std::string etag_of(const api::json& representation) {
  const std::string text = api::dump_json(representation);           // the body as the answer sends it
  const std::uint64_t hash = fnv1a(text, 0xcbf29ce484222325ULL);  // the standard offset basis
  char buf[24];
  std::snprintf(buf, sizeof buf, "\"%016llx\"", static_cast<unsigned long long>(hash));
  return buf;
}

}  // namespace pingpong::service
