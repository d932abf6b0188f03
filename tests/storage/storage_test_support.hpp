#pragma once
// Helpers shared by the storage tests: a temporary directory and canned records.

#include <stdlib.h>

#include <filesystem>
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

}  // namespace shakelab::storage::testing
