#pragma once
/// @file
/// Identifications of the plant (paper Section 3.2): the request, the identified hydraulic
/// parameters and quality figures (JSON documents), the spectra (float64 BLOBs), and the
/// approval history. Not RT-safe.

#include <complex>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "storage/database.hpp"
#include "storage/records.hpp"

namespace shakelab::storage {

struct NewIdentification {
  std::string request;  ///< the normalised request body (JSON)
  std::string created_at;
  std::string created_by;
};

struct IdentificationRecord {
  std::int64_t id = 0;
  std::string table_name;  ///< the shake table identified
  IdentificationStatus status = IdentificationStatus::kQueued;
  std::string request;
  std::string created_at;
  std::optional<std::string> started_at;
  std::optional<std::string> finished_at;
  std::string created_by;
  std::optional<std::string> error;       ///< failure message or interruption reason
  std::optional<std::string> hydraulics;  ///< identified hydraulic parameters (JSON)
  std::optional<std::string> quality;     ///< coherence/condition figures (JSON)
  bool approved = false;                  ///< holds its table's current approval
};

/// Named spectra of one identification. Real ones (freq_hz [Hz], coherence, ...) and complex
/// ones (af, frf, if, voltage_frf, ...); a name is used once across both maps.
struct Spectra {
  std::map<std::string, std::vector<double>> real;
  std::map<std::string, std::vector<std::complex<double>>> complex;
};

struct IdentificationResult {
  std::string finished_at;
  std::string hydraulics;  ///< JSON
  std::string quality;     ///< JSON
  Spectra spectra;
};

struct Approval {
  std::int64_t identification_id = 0;
  std::string approved_by;
  std::string approved_at;
  std::optional<std::string> superseded_at;  ///< null while this is the current approval
};

/// Identifications of every table; this repository creates and changes those of `table` (this
/// server's shake table) only: a change to another table's throws ForeignTable. Each table has
/// its own approved identification.
class IdentificationRepository {
 public:
  IdentificationRepository(Database& db, const std::string& table) : db_(db), table_(table) {}

  /// A new identification of this table, status queued. Returns its id.
  std::int64_t insert(const NewIdentification& identification);
  /// queued -> running. NotFound / Conflict (from any other status).
  void mark_running(std::int64_t id, const std::string& started_at);
  /// running -> completed, storing parameters, quality and all spectra in one transaction.
  /// NotFound / Conflict; ConstraintError (nothing written) for a spectrum name used twice.
  void complete(std::int64_t id, const IdentificationResult& result);
  /// queued|running -> failed (or aborted by an operator, or interrupted: a server stopping it
  /// at its shutdown) with the message. NotFound / Conflict; std::invalid_argument for any other status.
  void fail(std::int64_t id, const std::string& finished_at, const std::string& error,
            IdentificationStatus status = IdentificationStatus::kFailed);

  /// Any table's.
  std::optional<IdentificationRecord> get(std::int64_t id);
  /// Newest first, of the selected table(s) (records.hpp: "" own, "*" all, or a name).
  std::vector<IdentificationRecord> list(const Page& page, const TableSelector& table = {});
  std::int64_t count(const TableSelector& table = {});

  /// The named spectra (all when `names` is empty); names not stored are left out.
  Spectra get_spectra(std::int64_t id, std::span<const std::string> names = {});

  /// Makes `id` the approved identification, superseding the previous approval (stamped with
  /// `approved_at`) in the same transaction. Approving the current one again changes nothing.
  /// NotFound; Conflict unless the identification is completed. Returns the updated record.
  IdentificationRecord approve(std::int64_t id, const std::string& approved_by,
                               const std::string& approved_at);
  /// This table's currently approved identification, if any.
  std::optional<std::int64_t> approved_id();
  /// The approval history of one identification, oldest first.
  std::vector<Approval> approvals(std::int64_t id);
  /// Every approval of this table, oldest first.
  std::vector<Approval> approval_history();

 private:
  // NotFound when missing, ForeignTable when another table's.
  IdentificationStatus own_status(std::int64_t id);
  Database& db_;
  const std::string& table_;
};

}  // namespace shakelab::storage
