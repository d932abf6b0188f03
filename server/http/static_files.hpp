#pragma once
/// @file The web monitor's files, served read-only from one directory.
#include <string>

#include "server/http/http_types.hpp"

namespace shakelab::server::http {

/// Answers GET/HEAD for a file under `root` ("/" is index.html). False when there is no such
/// file or the path tries to leave the root. Of node_modules only the plotting library's
/// dist folder is served.
bool serve_static(const std::string& root, const RequestContext& ctx, Response& out);

}  // namespace shakelab::server::http
