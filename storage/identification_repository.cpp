#include "storage/identification_repository.hpp"

#include <algorithm>

#include "storage/blob.hpp"
#include "storage/errors.hpp"

namespace shakelab::storage {

namespace {

constexpr const char* kSelect =
    "SELECT i.id, i.status, i.request, i.created_at, i.started_at, i.finished_at, i.created_by, "
    "i.error, i.hydraulics, i.quality, EXISTS (SELECT 1 FROM identification_approvals a "
    "WHERE a.identification_id = i.id AND a.superseded_at IS NULL) FROM identifications i ";

IdentificationRecord read_identification(const Statement& s) {
  IdentificationRecord r;
  r.id = s.column_int64(0);
  r.status = parse_identification_status(s.column_text(1));
  r.request = s.column_text(2);
  r.created_at = s.column_text(3);
  r.started_at = s.column_optional_text(4);
  r.finished_at = s.column_optional_text(5);
  r.created_by = s.column_text(6);
  r.error = s.column_optional_text(7);
  r.hydraulics = s.column_optional_text(8);
  r.quality = s.column_optional_text(9);
  r.approved = s.column_int64(10) != 0;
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

IdentificationStatus IdentificationRepository::status_of(std::int64_t id) {
  auto s = db_.prepare("SELECT status FROM identifications WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) throw NotFound(id_text(id) + " does not exist");
  return parse_identification_status(s.column_text(0));
}

std::int64_t IdentificationRepository::insert(const NewIdentification& identification) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "INSERT INTO identifications (status, request, created_at, created_by) "
      "VALUES ('queued', ?, ?, ?)");
  s.bind(1, identification.request)
      .bind(2, identification.created_at)
      .bind(3, identification.created_by)
      .run();
  return db_.last_insert_rowid();
}

void IdentificationRepository::mark_running(std::int64_t id, const std::string& started_at) {
  Transaction t(db_);
  const auto status = status_of(id);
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
  const auto status = status_of(id);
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
                                    const std::string& error) {
  Transaction t(db_);
  const auto status = status_of(id);
  if (status != IdentificationStatus::kQueued && status != IdentificationStatus::kRunning) {
    throw Conflict(id_text(id) + " is " + std::string(to_string(status)) +
                   ", only a queued or running identification can fail");
  }
  auto s = db_.prepare(
      "UPDATE identifications SET status = 'failed', finished_at = ?, error = ? WHERE id = ?");
  s.bind(1, finished_at).bind(2, error).bind(3, id).run();
  t.commit();
}

std::optional<IdentificationRecord> IdentificationRepository::get(std::int64_t id) {
  auto lock = db_.lock();
  auto s = db_.prepare(std::string(kSelect) + "WHERE i.id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_identification(s);
}

std::vector<IdentificationRecord> IdentificationRepository::list(const Page& page) {
  validate(page);
  auto lock = db_.lock();
  auto s = db_.prepare(std::string(kSelect) + "ORDER BY i.id DESC LIMIT ? OFFSET ?");
  s.bind(1, page.limit).bind(2, page.offset);
  std::vector<IdentificationRecord> out;
  while (s.step()) out.push_back(read_identification(s));
  return out;
}

std::int64_t IdentificationRepository::count() {
  auto lock = db_.lock();
  auto s = db_.prepare("SELECT count(*) FROM identifications");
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
  const auto status = status_of(id);
  if (status != IdentificationStatus::kCompleted) {
    throw Conflict(id_text(id) + " is " + std::string(to_string(status)) +
                   ", only a completed identification can be approved");
  }
  if (approved_id() != id) {
    {
      auto s = db_.prepare(
          "UPDATE identification_approvals SET superseded_at = ? WHERE superseded_at IS NULL");
      s.bind(1, approved_at).run();
    }
    auto s = db_.prepare(
        "INSERT INTO identification_approvals (identification_id, approved_by, approved_at) "
        "VALUES (?, ?, ?)");
    s.bind(1, id).bind(2, approved_by).bind(3, approved_at).run();
  }
  auto record = get(id);
  t.commit();
  return *record;
}

std::optional<std::int64_t> IdentificationRepository::approved_id() {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT identification_id FROM identification_approvals WHERE superseded_at IS NULL");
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
      "FROM identification_approvals ORDER BY id");
  return read_approvals(s);
}

}  // namespace shakelab::storage
