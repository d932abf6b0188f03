#include "storage/archive.hpp"

#include "storage/migrations.hpp"

namespace shakelab::storage {

Archive::Archive(const std::string& path)
    : db_(path), specs_(db_), identifications_(db_), runs_(db_), audit_(db_), tokens_(db_) {
  migrate(db_);
}

RecoveryCount Archive::mark_interrupted_on_startup(std::string_view reason, const std::string& at) {
  Transaction t(db_);
  RecoveryCount count;
  {
    auto s = db_.prepare(
        "UPDATE runs SET status = 'interrupted', finished_at = ?1, error = ?2 "
        "WHERE status IN ('queued', 'running')");
    s.bind(1, at).bind(2, reason).run();
    count.runs = db_.changes();
  }
  {
    auto s = db_.prepare(
        "UPDATE identifications SET status = 'interrupted', finished_at = ?1, error = ?2 "
        "WHERE status IN ('queued', 'running')");
    s.bind(1, at).bind(2, reason).run();
    count.identifications = db_.changes();
  }
  t.commit();
  return count;
}

std::string Archive::integrity_check() {
  auto lock = db_.lock();
  auto s = db_.prepare("PRAGMA integrity_check");
  std::string out;
  while (s.step()) {
    if (!out.empty()) out += "\n";
    out += s.column_text(0);
  }
  return out;
}

}  // namespace shakelab::storage
