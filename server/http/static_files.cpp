#include "server/http/static_files.hpp"

#include <array>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "server/http/problem.hpp"

namespace pingpong::http {

namespace fs = std::filesystem;

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

// Whether `p` lies inside `root` (both canonical): root's components are a prefix of p's.
bool inside(const fs::path& root, const fs::path& p) {
  auto r = root.begin();
  auto q = p.begin();
  for (; r != root.end(); ++r, ++q) {
    if (r->empty() && std::next(r) == root.end()) break;  // a trailing "/" of root
    if (q == p.end() || *r != *q) return false;
  }
  return true;
}

constexpr std::uintmax_t kMaxStaticFile = 64u << 20;

}  // namespace

std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hex_value(text[i + 1]);
      const int lo = hex_value(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else if (c == '+' && plus_is_space) {
      out.push_back(' ');
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::string_view mime_type(std::string_view filename) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".map", "application/json"},
      {".woff2", "font/woff2"},
      {".webmanifest", "application/manifest+json"},
      {".wasm", "application/wasm"},
  }};
  const auto dot = filename.rfind('.');
  const auto slash = filename.rfind('/');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) {
    return "application/octet-stream";
  }
  const std::string ext = lower(filename.substr(dot));
  for (const auto& [e, type] : kTypes) {
    if (e == ext) return type;
  }
  return "application/octet-stream";
}

std::optional<fs::path> resolve_static(const fs::path& root, std::string_view request_path) {
  if (root.empty()) return std::nullopt;
  if (const auto q = request_path.find_first_of("?#"); q != std::string_view::npos) {
    request_path = request_path.substr(0, q);
  }
  if (request_path.empty() || request_path.front() != '/') return std::nullopt;
  auto decoded = percent_decode(request_path);
  if (!decoded) return std::nullopt;
  std::string& path = *decoded;
  if (path.find('\0') != std::string::npos || path.find('\\') != std::string::npos) {
    return std::nullopt;
  }
  // Segment by segment: no "..", and no empty segment but the first (no "//", no absolute
  // path once the leading "/" is gone).
  std::string rel = path.substr(1);
  if (rel.empty() || rel.back() == '/') rel += "index.html";
  std::size_t start = 0;
  while (start <= rel.size()) {
    const auto end = std::min(rel.find('/', start), rel.size());
    const std::string_view segment(rel.data() + start, end - start);
    if (segment.empty() || segment == ".." || segment == ".") return std::nullopt;
    start = end + 1;
  }
  const fs::path relative(rel);
  if (relative.is_absolute() || relative.has_root_name()) return std::nullopt;

  std::error_code ec;
  const fs::path base = fs::weakly_canonical(root, ec);
  if (ec) return std::nullopt;
  fs::path full = fs::weakly_canonical(base / relative, ec);
  if (ec || !inside(base, full)) return std::nullopt;
  if (fs::is_directory(full, ec)) {
    full = fs::weakly_canonical(full / "index.html", ec);
    if (ec || !inside(base, full)) return std::nullopt;
  }
  if (!fs::is_regular_file(full, ec) || ec) return std::nullopt;
  return full;
}

Response serve_static(const Request& req, const fs::path& root) {
  const unsigned version = req.version();
  const bool keep_alive = req.keep_alive();
  if (root.empty()) {
    return problem(404, "no dashboard is served (the server was started without --web)", {},
                   version, keep_alive);
  }
  const auto file = resolve_static(root, std::string_view(req.target().data(),
                                                          req.target().size()));
  if (!file) return problem(404, "no such file", {}, version, keep_alive);
  std::error_code ec;
  const auto size = fs::file_size(*file, ec);
  if (ec || size > kMaxStaticFile) return problem(404, "no such file", {}, version, keep_alive);
  std::ifstream in(*file, std::ios::binary);
  if (!in) return problem(404, "no such file", {}, version, keep_alive);
  std::ostringstream ss;
  ss << in.rdbuf();
  Response res{bhttp::status::ok, version};
  res.set(bhttp::field::content_type, std::string(mime_type(file->filename().string())));
  res.set(bhttp::field::cache_control, "no-cache");
  res.set("X-Content-Type-Options", "nosniff");
  res.keep_alive(keep_alive);
  res.body() = ss.str();
  res.prepare_payload();
  if (req.method() == bhttp::verb::head) {
    // The same headers as GET (Content-Length of the file), no body.
    const auto length = res.body().size();
    res.body().clear();
    res.content_length(length);
  }
  return res;
}

}  // namespace pingpong::http
