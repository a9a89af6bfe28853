#include "server/http/preconditions.hpp"

namespace pingpong::http {

namespace {

bool is_ows(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_ows(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_ows(s.back())) s.remove_suffix(1);
  return s;
}

// entity-tag = [ "W/" ] DQUOTE *etagc DQUOTE, etagc = %x21 / %x23-7E / obs-text
bool is_entity_tag(std::string_view t) {
  if (t.starts_with("W/")) t.remove_prefix(2);
  if (t.size() < 2 || t.front() != '"' || t.back() != '"') return false;
  for (const char c : t.substr(1, t.size() - 2)) {
    const auto u = static_cast<unsigned char>(c);
    if (u == '"' || u <= 0x20 || u == 0x7f) return false;
  }
  return true;
}

std::string_view opaque(std::string_view t) { return t.starts_with("W/") ? t.substr(2) : t; }

}  // namespace

bool EntityTagList::strong_match(std::string_view etag) const {
  if (any) return true;
  if (etag.starts_with("W/")) return false;
  for (const auto& t : tags) {
    if (t == etag) return true;  // a W/ tag in the list never equals a strong one
  }
  return false;
}

bool EntityTagList::weak_match(std::string_view etag) const {
  if (any) return true;
  for (const auto& t : tags) {
    if (opaque(t) == opaque(etag)) return true;
  }
  return false;
}

std::optional<EntityTagList> entity_tags(const Request& req, bhttp::field field) {
  const auto [first, last] = req.equal_range(field);
  if (first == last) return std::nullopt;
  EntityTagList out;
  for (auto it = first; it != last; ++it) {
    std::string_view value(it->value().data(), it->value().size());
    if (trim(value) == "*") {
      out.any = true;
      continue;
    }
    while (!value.empty()) {  // 1#entity-tag; an entity tag has no comma inside
      const auto comma = value.find(',');
      const auto element = trim(value.substr(0, comma));
      if (is_entity_tag(element)) out.tags.emplace_back(element);
      value = comma == std::string_view::npos ? std::string_view{} : value.substr(comma + 1);
    }
  }
  return out;
}

void if_match(const Request& req, const std::string& current_etag) {
  const auto list = entity_tags(req, bhttp::field::if_match);
  if (list && !list->strong_match(current_etag)) throw PreconditionFailed(current_etag);
}

bool not_modified(const Request& req, std::string_view current_etag) {
  if (req.method() != bhttp::verb::get && req.method() != bhttp::verb::head) return false;
  const auto list = entity_tags(req, bhttp::field::if_none_match);
  return list && list->weak_match(current_etag);
}

}  // namespace pingpong::http
