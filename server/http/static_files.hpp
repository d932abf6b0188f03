#pragma once
/// @file The web monitor's files, served read-only from one directory (the web root).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "server/http/http_types.hpp"

namespace shakelab::server::http {

/// The file a request path names under `root`, or nullopt. The path is split on '/' first and
/// each segment percent-decoded strictly; a segment that is empty ("//"), ".", "..", hidden
/// (".x"), or that decodes to '/', '\', NUL, a control character or invalid UTF-8 refuses the
/// whole path. The joined path is then canonicalised (symbolic links resolved) and must still
/// lie inside the canonical root and be a regular file. "/" is index.html; of node_modules
/// only the plotting library's dist folder is served.
[[nodiscard]] std::optional<std::filesystem::path> resolve_static(const std::string& root,
                                                                  std::string_view raw_path);

/// Answers GET/HEAD for a file under `root` (see resolve_static). False when there is no such
/// file, and the router answers a problem+json 404. Nothing outside the root is ever read.
bool serve_static(const std::string& root, const RequestContext& ctx, Response& out);

}  // namespace shakelab::server::http
