#pragma once
/// @file
/// Exceptions thrown by the archive. None of the archive is real-time code.

#include <stdexcept>
#include <string>

namespace shakelab::storage {

/// Any failure of the archive: a database error (the backend's message attached, with SQLite's
/// extended result code or PostgreSQL's SQLSTATE), a corrupt BLOB, a database newer than this
/// binary, an unreachable server.
class StorageError : public std::runtime_error {
 public:
  explicit StorageError(const std::string& what, int sqlite_code = 0, std::string sqlstate = {})
      : std::runtime_error(what), sqlite_code_(sqlite_code), sqlstate_(std::move(sqlstate)) {}
  /// Extended SQLite result code (e.g. SQLITE_CONSTRAINT_UNIQUE), 0 when not from SQLite.
  int sqlite_code() const noexcept { return sqlite_code_; }
  /// PostgreSQL SQLSTATE (e.g. "23505"), empty when not from PostgreSQL.
  const std::string& sqlstate() const noexcept { return sqlstate_; }

 private:
  int sqlite_code_;
  std::string sqlstate_;
};

/// An SQL constraint was violated (UNIQUE, CHECK, NOT NULL, FOREIGN KEY): the statement and the
/// enclosing transaction, if the caller lets the exception escape, wrote nothing.
class ConstraintError : public StorageError {
 public:
  /// Which constraint, the same on both backends.
  enum class Kind { kUnique, kForeignKey, kCheck, kNotNull, kOther };
  ConstraintError(const std::string& what, Kind kind, int sqlite_code = 0,
                  std::string sqlstate = {})
      : StorageError(what, sqlite_code, std::move(sqlstate)), kind_(kind) {}
  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

/// The request conflicts with the state of the archive: an identification that is not completed
/// cannot be approved, a run that already finished cannot be finished again. Maps to HTTP 409.
class Conflict : public StorageError {
 public:
  explicit Conflict(const std::string& what) : StorageError(what) {}
};

/// A write to a record of another shake table: in a shared archive, each server changes only
/// its own table's records; the others' are read-only. A Conflict (HTTP 409).
class ForeignTable : public Conflict {
 public:
  explicit ForeignTable(const std::string& what) : Conflict(what) {}
};

/// The referenced row does not exist. Maps to HTTP 404.
class NotFound : public StorageError {
 public:
  explicit NotFound(const std::string& what) : StorageError(what) {}
};

}  // namespace shakelab::storage
