#include "storage/identification_repository.hpp"

#include <stdexcept>

#include <algorithm>

#include "storage/blob.hpp"
#include "storage/errors.hpp"
#include "storage/ownership.hpp"

namespace shakelab::storage {

namespace {

constexpr const char* kSelect =
    "SELECT i.id, i.table_name, i.status, i.request, i.created_at, i.started_at, i.finished_at, "
    "i.created_by, "
    "i.error, i.hydraulics, i.quality, EXISTS (SELECT 1 FROM identification_approvals a "
    "WHERE a.identification_id = i.id AND a.superseded_at IS NULL) FROM identifications i ";

IdentificationRecord read_identification(const Statement& s) {
  IdentificationRecord r;
  r.id = s.column_int64(0);
  r.table_name = s.column_text(1);
  r.status = parse_identification_status(s.column_text(2));
  r.request = s.column_text(3);
  r.created_at = s.column_text(4);
  r.started_at = s.column_optional_text(5);
  r.finished_at = s.column_optional_text(6);
  r.created_by = s.column_text(7);
  r.error = s.column_optional_text(8);
  r.hydraulics = s.column_optional_text(9);
  r.quality = s.column_optional_text(10);
  r.approved = s.column_int64(11) != 0;
  return r;
}

std::vector<Approval> read_approvals(Statement& s) {
  std::vector<Approval> out;
  while (s.step()) {
    out.push_back(
        {s.column_int64(0), s.column_text(1), s.column_text(2), s.column_optional_text(3)});
  }
  return out;
}

std::string id_text(std::int64_t id) { return "identification " + std::to_string(id); }

}  // namespace

IdentificationStatus IdentificationRepository::own_status(std::int64_t id) {
  return parse_identification_status(
      detail::own_status(db_, "identifications", id, table_, id_text(id)));
}

std::int64_t IdentificationRepository::insert(const NewIdentification& identification) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "INSERT INTO identifications (table_name, status, request, created_at, created_by) "
      "VALUES (?, 'queued', ?, ?, ?) RETURNING id");
  return s.bind(1, table_)
      .bind(2, identification.request)
      .bind(3, identification.created_at)
      .bind(4, identification.created_by)
      .run_returning_id();
}

void IdentificationRepository::mark_running(std::int64_t id, const std::string& started_at) {
  Transaction t(db_);
  const auto status = own_status(id);
  if (status != IdentificationStatus::kQueued) {
    throw Conflict(id_text(id) + " is " + std::string(to_string(status)) + ", not queued");
  }
  auto s =
      db_.prepare("UPDATE identifications SET status = 'running', started_at = ? WHERE id = ?");
  s.bind(1, started_at).bind(2, id).run();
  t.commit();
}

void IdentificationRepository::complete(std::int64_t id, const IdentificationResult& result) {
  for (const auto& [name, values] : result.spectra.real) {
    if (name.empty()) throw std::invalid_argument("spectrum name must not be empty");
  }
  for (const auto& [name, values] : result.spectra.complex) {
    if (name.empty()) throw std::invalid_argument("spectrum name must not be empty");
  }
  Transaction t(db_);
  const auto status = own_status(id);
  if (status != IdentificationStatus::kRunning) {
    throw Conflict(id_text(id) + " is " + std::string(to_string(status)) +
                   ", only a running identification can complete");
  }
  {
    auto s = db_.prepare(
        "UPDATE identifications SET status = 'completed', finished_at = ?, hydraulics = ?, "
        "quality = ?, error = NULL WHERE id = ?");
    s.bind(1, result.finished_at)
        .bind(2, result.hydraulics)
        .bind(3, result.quality)
        .bind(4, id)
        .run();
  }
  auto ins = [&](const std::string& name, const char* kind, const std::vector<std::byte>& blob) {
    auto s = db_.prepare(
        "INSERT INTO identification_spectra (identification_id, name, kind, data) "
        "VALUES (?, ?, ?, ?)");
    s.bind(1, id).bind(2, name).bind(3, kind).bind_blob(4, blob).run();
  };
  for (const auto& [name, values] : result.spectra.real) ins(name, "real", encode_f64(values));
  for (const auto& [name, values] : result.spectra.complex) {
    ins(name, "complex", encode_c128(values));
  }
  t.commit();
}

void IdentificationRepository::fail(std::int64_t id, const std::string& finished_at,
                                    const std::string& error, IdentificationStatus end) {
  if (end != IdentificationStatus::kFailed && end != IdentificationStatus::kInterrupted &&
      end != IdentificationStatus::kAborted)
    throw std::invalid_argument(id_text(id) + " cannot end as '" + std::string(to_string(end)) +
                                "' (aborted, failed or interrupted)");
  Transaction t(db_);
  const auto status = own_status(id);
  if (status != IdentificationStatus::kQueued && status != IdentificationStatus::kRunning) {
    throw Conflict(id_text(id) + " is " + std::string(to_string(status)) +
                   ", only a queued or running identification can fail");
  }
  auto s =
      db_.prepare("UPDATE identifications SET status = ?, finished_at = ?, error = ? WHERE id = ?");
  s.bind(1, to_string(end)).bind(2, finished_at).bind(3, error).bind(4, id).run();
  t.commit();
}

std::optional<IdentificationRecord> IdentificationRepository::get(std::int64_t id) {
  auto lock = db_.lock();
  auto s = db_.prepare(std::string(kSelect) + "WHERE i.id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_identification(s);
}

std::vector<IdentificationRecord> IdentificationRepository::list(const Page& page,
                                                                 const TableSelector& table) {
  validate(page);
  const auto scope = detail::table_param(table, table_);
  auto lock = db_.lock();
  // The table condition only when there is one, so that identifications_by_table serves it.
  auto s = db_.prepare(std::string(kSelect) + (scope ? "WHERE i.table_name = ? " : "") +
                       "ORDER BY i.id DESC LIMIT ? OFFSET ?");
  int i = 1;
  if (scope) s.bind(i++, *scope);
  s.bind(i, page.limit).bind(i + 1, page.offset);
  std::vector<IdentificationRecord> out;
  while (s.step()) out.push_back(read_identification(s));
  return out;
}

std::int64_t IdentificationRepository::count(const TableSelector& table) {
  const auto scope = detail::table_param(table, table_);
  auto lock = db_.lock();
  auto s = db_.prepare(scope ? "SELECT count(*) FROM identifications WHERE table_name = ?"
                             : "SELECT count(*) FROM identifications");
  if (scope) s.bind(1, *scope);
  s.step();
  return s.column_int64(0);
}

Spectra IdentificationRepository::get_spectra(std::int64_t id, std::span<const std::string> names) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT name, kind, data FROM identification_spectra WHERE identification_id = ?");
  s.bind(1, id);
  Spectra out;
  while (s.step()) {
    std::string name = s.column_text(0);
    if (!names.empty() && std::find(names.begin(), names.end(), name) == names.end()) continue;
    if (s.column_text(1) == "complex") {
      out.complex.emplace(std::move(name), decode_c128(s.column_blob(2)));
    } else {
      out.real.emplace(std::move(name), decode_f64(s.column_blob(2)));
    }
  }
  return out;
}

IdentificationRecord IdentificationRepository::approve(std::int64_t id,
                                                       const std::string& approved_by,
                                                       const std::string& approved_at) {
  Transaction t(db_);
  // Two engineers approving on one table at once take turns instead of one failing on the
  // one-current-approval index.
  db_.lock_key("approve:" + table_);
  const auto status = own_status(id);
  if (status != IdentificationStatus::kCompleted) {
    const bool pending =
        status == IdentificationStatus::kQueued || status == IdentificationStatus::kRunning;
    throw Conflict(id_text(id) + " is " + std::string(to_string(status)) +
                   (pending ? " and can be approved once it has completed; wait for its status "
                              "to be completed"
                            : "; only a completed identification can be approved"));
  }
  if (approved_id() != id) {
    {
      auto s = db_.prepare(
          "UPDATE identification_approvals SET superseded_at = ? "
          "WHERE superseded_at IS NULL AND table_name = ?");
      s.bind(1, approved_at).bind(2, table_).run();
    }
    auto s = db_.prepare(
        "INSERT INTO identification_approvals (table_name, identification_id, approved_by, "
        "approved_at) VALUES (?, ?, ?, ?)");
    s.bind(1, table_).bind(2, id).bind(3, approved_by).bind(4, approved_at).run();
  }
  auto record = get(id);
  t.commit();
  return *record;
}

std::optional<std::int64_t> IdentificationRepository::approved_id() {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT identification_id FROM identification_approvals "
      "WHERE superseded_at IS NULL AND table_name = ?");
  s.bind(1, table_);
  if (!s.step()) return std::nullopt;
  return s.column_int64(0);
}

std::vector<Approval> IdentificationRepository::approvals(std::int64_t id) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT identification_id, approved_by, approved_at, superseded_at "
      "FROM identification_approvals WHERE identification_id = ? ORDER BY id");
  s.bind(1, id);
  return read_approvals(s);
}

std::vector<Approval> IdentificationRepository::approval_history() {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT identification_id, approved_by, approved_at, superseded_at "
      "FROM identification_approvals WHERE table_name = ? ORDER BY id");
  s.bind(1, table_);
  return read_approvals(s);
}

}  // namespace shakelab::storage
