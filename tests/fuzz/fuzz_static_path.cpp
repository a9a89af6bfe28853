// The dashboard's static files: whatever the request path (percent-encoded, doubly encoded,
// with NULs, backslashes, dot segments, symbolic links), what it resolves to is a regular file
// inside the web root. The root holds a few files, a folder and a link that points out of it.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "server/http/static_files.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace fs = std::filesystem;

namespace {

struct WebRoot {
  fs::path base, root;
  WebRoot() {
    base = fs::temp_directory_path() / ("pingpong-fuzz-static-" + std::to_string(::getpid()));
    root = base / "web";
    fs::create_directories(root / "js");
    std::ofstream(root / "index.html") << "<!doctype html>";
    std::ofstream(root / "js" / "app.js") << "export {};";
    std::ofstream(base / "secret.txt") << "outside the root";
    std::error_code ec;
    fs::create_symlink(base / "secret.txt", root / "link.txt", ec);
    root = fs::canonical(root);
  }
  ~WebRoot() {
    std::error_code ec;
    fs::remove_all(base, ec);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pingpong;
  static const WebRoot web;
  const std::string path(fuzz::as_text(data, size));
  const auto resolved = http::resolve_static(web.root, path);
  if (!resolved) return 0;
  const fs::path file = fs::canonical(*resolved);
  const auto rel = file.lexically_relative(web.root);
  if (rel.empty() || *rel.begin() == ".." || !fs::is_regular_file(file)) {
    std::fprintf(stderr, "request path escaped the root: %s -> %s\n", path.c_str(),
                 file.c_str());
    std::abort();
  }
  return 0;
}
