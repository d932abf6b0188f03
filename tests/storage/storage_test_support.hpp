#pragma once
// Helpers shared by the storage tests: a temporary directory, canned records, and the
// parameterised fixture that runs a test against both backends.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <string>

#include "storage/archive.hpp"

namespace shakelab::storage::testing {

/// A fresh directory under the system temp dir, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir() {
    std::string templ = (std::filesystem::temp_directory_path() / "shakelab-storage-XXXXXX");
    if (mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

enum class Backend { kSqlite, kPostgres };

inline std::string backend_name(const ::testing::TestParamInfo<Backend>& info) {
  return info.param == Backend::kSqlite ? "Sqlite" : "Postgres";
}

/// The scratch PostgreSQL server scripts/test starts (scripts/pg-scratch), or "" when none.
inline std::string postgres_base_url() {
  const char* url = std::getenv("SHAKELAB_TEST_PG_URL");
  return url != nullptr ? url : "";
}

/// A fresh, empty archive location per test: an SQLite file in a temporary directory, or a
/// schema of its own on the scratch PostgreSQL server (dropped afterwards), so tests run in
/// parallel without seeing each other. PostgreSQL tests are skipped when no scratch server is
/// configured (SHAKELAB_TEST_PG_URL), never run against someone else's server.
class BackendTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::kSqlite) {
      url_ = "sqlite://" + dir_.file("shakelab.db");
      return;
    }
    const std::string base = postgres_base_url();
    if (base.empty()) {
      GTEST_SKIP() << "no scratch PostgreSQL (SHAKELAB_TEST_PG_URL unset; scripts/test sets it)";
    }
    std::random_device rd;
    schema_ = "test_" + std::to_string(getpid()) + "_" + std::to_string(rd() % 1000000000u);
    admin_ = open_database(base);
    admin_->exec("CREATE SCHEMA " + schema_);
    url_ = base + (base.find('?') == std::string::npos ? "?" : "&") + "options=-csearch_path%3D" +
           schema_;
  }
  void TearDown() override {
    if (admin_) admin_->exec("DROP SCHEMA " + schema_ + " CASCADE");
  }

  bool postgres() const { return GetParam() == Backend::kPostgres; }
  /// Shared by every archive the test opens.
  const std::string& url() const { return url_; }
  /// Like url(), but an in-memory SQLite database where the test needs no second connection
  /// (a file pays an fsync per commit).
  std::string private_url() const { return postgres() ? url_ : ":memory:"; }
  std::unique_ptr<Archive> open(const std::string& table = std::string(kDefaultTableName)) {
    return std::make_unique<Archive>(url_, table);
  }

 private:
  TempDir dir_;
  std::unique_ptr<Database> admin_;
  std::string schema_;
  std::string url_;
};

#define SHAKELAB_BOTH_BACKENDS(Fixture)                                                         \
  INSTANTIATE_TEST_SUITE_P(Backends, Fixture,                                                   \
                           ::testing::Values(::shakelab::storage::testing::Backend::kSqlite,    \
                                             ::shakelab::storage::testing::Backend::kPostgres), \
                           ::shakelab::storage::testing::backend_name)

inline NewSpec sample_spec(const std::string& name = "paper-random") {
  return {name,
          "2026-12-14T10:00:00.000Z",
          "alice",
          "random",
          "fl_tvc",
          std::string(R"({"name":")")
              .append(name)
              .append(R"(","reference":{"kind":"random","band_hz":[1,80]}})"),
          R"({"duration_s":20})"};
}

inline NewRun sample_run(std::int64_t spec_id, std::optional<std::int64_t> identification_id = {}) {
  return {spec_id, identification_id, -6.0, R"({"spec_id":1})", "2026-12-14T10:05:00.000Z", "bob"};
}

inline RunResult outcome(RunStatus status, const std::string& finished_at) {
  RunResult r;
  r.status = status;
  r.finished_at = finished_at;
  return r;
}

inline std::int64_t completed_identification(IdentificationRepository& repo,
                                             const std::string& finished_at) {
  const auto id = repo.insert({R"({"blocks":16})", "2026-12-14T09:00:00.000Z", "carol"});
  repo.mark_running(id, "2026-12-14T09:00:01.000Z");
  repo.complete(id, {finished_at, R"({"area_m2":0.0059})", R"({"min_coherence_in_band":0.9})", {}});
  return id;
}

/// Rows of an archive table, straight from the database.
inline std::int64_t count_rows(Archive& archive, const std::string& table) {
  auto& db = archive.database();
  auto lock = db.lock();
  auto s = db.prepare("SELECT count(*) FROM " + table);
  s.step();
  return s.column_int64(0);
}

}  // namespace shakelab::storage::testing
