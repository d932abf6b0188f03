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
  std::string table_name;  ///< the shake table (server) that created it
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

/// Specs of the archive; new ones belong to `table` (this server's shake table).
class SpecRepository {
 public:
  SpecRepository(Database& db, const std::string& table) : db_(db), table_(table) {}

  /// Returns the new id.
  std::int64_t insert(const NewSpec& spec);
  /// Any table's spec.
  std::optional<SpecRecord> get(std::int64_t id);
  /// Newest first, of the selected table(s) (records.hpp: "" own, "*" all, or a name).
  std::vector<SpecRecord> list(const Page& page, SpecFields fields = SpecFields::kFull,
                               const TableSelector& table = {});
  std::int64_t count(const TableSelector& table = {});
  /// kInUse when any run references the spec (enforced by the foreign key, ON DELETE RESTRICT).
  /// ForeignTable for another table's spec.
  DeleteResult remove(std::int64_t id);

 private:
  Database& db_;
  const std::string& table_;
};

}  // namespace shakelab::storage
