#pragma once
/// @file
/// Test specifications: immutable once created (a change is a new spec). Not RT-safe.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "storage/database.hpp"
#include "storage/records.hpp"

namespace shakelab::storage {

/// What the server stores for a new spec.
struct NewSpec {
  std::string name;
  std::string created_at;       ///< RFC 3339
  std::string created_by;       ///< actor (token name)
  std::string reference_kind;   ///< random | sine_sweep | record | "" (open_loop without one)
  std::string controller_kind;  ///< fl_tvc | fl | classical | open_loop
  std::string document;         ///< the normalised spec body (JSON text, opaque here)
  std::string summary = "{}";   ///< small derived figures (reference_summary JSON), for lists
};

struct SpecRecord {
  std::int64_t id = 0;
  std::string name;
  std::string created_at;
  std::string created_by;
  std::string reference_kind;
  std::string controller_kind;
  std::string document;  ///< empty when listed with SpecFields::kSummary
  std::string summary;
};

/// kSummary leaves out the document, which can hold megabytes of record samples.
enum class SpecFields { kFull, kSummary };

enum class DeleteResult { kDeleted, kNotFound, kInUse };

class SpecRepository {
 public:
  explicit SpecRepository(Database& db) : db_(db) {}

  /// Returns the new id.
  std::int64_t insert(const NewSpec& spec);
  std::optional<SpecRecord> get(std::int64_t id);
  /// Newest first.
  std::vector<SpecRecord> list(const Page& page, SpecFields fields = SpecFields::kFull);
  std::int64_t count();
  /// kInUse when any run references the spec (enforced by the foreign key, ON DELETE RESTRICT).
  DeleteResult remove(std::int64_t id);

 private:
  Database& db_;
};

}  // namespace shakelab::storage
