#include "storage/archive_url.hpp"

#include <libpq-fe.h>

#include <cstring>
#include <stdexcept>
#include <string>

namespace shakelab::storage {

namespace {

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

constexpr const char* kUsePasswordFile =
    "put it in a password file (PGPASSFILE, ~/.pgpass, or ?passfile=PATH)";

// A password in the URL would end up in shell history, `ps` and logs: refuse it outright. The
// URL goes through libpq's own parser, so whatever it would connect with is what is checked
// (percent-encoded keys, a '?' inside the user info). libpq's parse errors quote the URL, and a
// password with it: the refusal says what form is expected instead.
void check_postgres_url(const std::string& url) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(url.c_str(), &error);
  if (options == nullptr) {
    PQfreemem(error);
    throw std::invalid_argument(
        "archive URL is not a valid PostgreSQL connection URI (expected "
        "postgresql://USER@HOST:PORT/DB[?PARAM=VALUE&...], with special characters "
        "percent-encoded)");
  }
  bool password = false;
  for (const PQconninfoOption* o = options; o->keyword != nullptr; ++o) {
    if (std::strcmp(o->keyword, "password") == 0 && o->val != nullptr) password = true;
  }
  PQconninfoFree(options);
  if (password) {
    throw std::invalid_argument(std::string("archive URL must not contain a password: ") +
                                kUsePasswordFile);
  }
}

// The scheme of a URL for an error message: at most 16 printable characters of it.
std::string scheme_of(std::string_view url) {
  std::string out;
  for (char c : url.substr(0, url.find("://"))) {
    if (out.size() == 16) return out + "...";
    out += (c >= 0x21 && c <= 0x7e) ? c : '?';
  }
  return out;
}

}  // namespace

ArchiveLocation parse_archive_url(const std::string& url) {
  // libpq and SQLite take C strings: what follows a NUL would be silently cut off.
  if (url.find('\0') != std::string::npos) {
    throw std::invalid_argument("archive location contains a NUL byte");
  }
  if (starts_with(url, "postgresql://") || starts_with(url, "postgres://")) {
    check_postgres_url(url);
    return {Dialect::kPostgres, url};
  }
  if (starts_with(url, "sqlite://")) {
    std::string path = url.substr(std::string_view("sqlite://").size());
    if (path.empty()) throw std::invalid_argument("archive URL 'sqlite://' names no file");
    return {Dialect::kSqlite, std::move(path)};
  }
  if (url.find("://") != std::string::npos) {
    // Not the URL itself: an unknown scheme may still carry a password after it.
    throw std::invalid_argument("archive URL: unknown scheme '" + scheme_of(url) +
                                "' (expected sqlite:///PATH or postgresql://USER@HOST:PORT/DB)");
  }
  if (url.empty()) throw std::invalid_argument("archive location is empty");
  return {Dialect::kSqlite, url};
}

TableSelector parse_table_selector(std::string_view text) {
  if (!text.empty() && text != kAllTables) validate_table_name(text);
  return TableSelector(text);
}

}  // namespace shakelab::storage
