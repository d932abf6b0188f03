#pragma once
/// @file
/// Exceptions thrown by the archive. None of the archive is real-time code.

#include <stdexcept>
#include <string>

namespace shakelab::storage {

/// Any failure of the archive: an SQLite return code other than success (message and extended
/// result code of SQLite attached), a corrupt BLOB, a database newer than this binary.
class StorageError : public std::runtime_error {
 public:
  explicit StorageError(const std::string& what, int sqlite_code = 0)
      : std::runtime_error(what), sqlite_code_(sqlite_code) {}
  /// Extended SQLite result code (e.g. SQLITE_CONSTRAINT_UNIQUE), 0 when not from SQLite.
  int sqlite_code() const noexcept { return sqlite_code_; }

 private:
  int sqlite_code_;
};

/// An SQL constraint was violated (UNIQUE, CHECK, NOT NULL, FOREIGN KEY): the statement and the
/// enclosing transaction, if the caller lets the exception escape, wrote nothing.
class ConstraintError : public StorageError {
 public:
  using StorageError::StorageError;
};

/// The request conflicts with the state of the archive: an identification that is not completed
/// cannot be approved, a run that already finished cannot be finished again. Maps to HTTP 409.
class Conflict : public StorageError {
 public:
  explicit Conflict(const std::string& what) : StorageError(what) {}
};

/// The referenced row does not exist. Maps to HTTP 404.
class NotFound : public StorageError {
 public:
  explicit NotFound(const std::string& what) : StorageError(what) {}
};

}  // namespace shakelab::storage
