// The dashboard's static files, served from one folder (`pingpong serve --web`) and never from
// outside it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "server/http/types.hpp"

namespace pingpong::http {

// Decodes %XX escapes once; nullopt for a malformed escape. ('+' stays '+': this is a path.)
std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space = false);

// The MIME type of a file name by its extension ("application/octet-stream" when unknown).
std::string_view mime_type(std::string_view filename);

// The file under `root` that the (still percent-encoded) request path names, or nullopt when it
// names none: a malformed escape, a NUL, a backslash, a ".." segment, an absolute path once
// decoded, a path that leaves root after resolving symbolic links, or no regular file there.
// "/" and every path ending in "/" name index.html in that folder.
std::optional<std::filesystem::path> resolve_static(const std::filesystem::path& root,
                                                    std::string_view request_path);

// GET (or HEAD) of a static file: 200 with the file and its MIME type, 404 problem+json when
// there is no such file or no web root.
Response serve_static(const Request& req, const std::filesystem::path& root);

}  // namespace pingpong::http
