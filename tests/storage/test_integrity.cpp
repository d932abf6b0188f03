// Archive::integrity_check on both backends: a healthy archive is "ok"; a signal whose
// recorded size disagrees with its data, data that does not decode (full check only), and on
// PostgreSQL an index left invalid are each reported.

#include <gtest/gtest.h>

#include "storage/archive.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class Integrity : public testing::BackendTest {
 protected:
  std::int64_t run_with_signals(Archive& a) {
    const auto spec = a.specs().insert(testing::sample_spec());
    const auto ident = testing::completed_identification(a.identifications(), "t");
    a.identifications().approve(ident, "eve", "t");
    const auto run = a.runs().insert(testing::sample_run(spec, ident));
    std::vector<double> x(500);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.5 * static_cast<double>(i);
    a.runs().finish(run, testing::outcome(RunStatus::kCompleted, "t"),
                    std::vector<Signal>{{"a", 1e-4, x}, {"x", 1e-4, x}});
    return run;
  }
  void exec(Archive& a, const std::string& sql) {
    auto lock = a.database().lock();
    a.database().exec(sql);
  }
};
SHAKELAB_BOTH_BACKENDS(Integrity);

TEST_P(Integrity, HealthyArchiveIsOk) {
  auto a = open();
  EXPECT_EQ(a->integrity_check(), "ok");
  run_with_signals(*a);
  EXPECT_EQ(a->integrity_check(), "ok");
  EXPECT_EQ(a->integrity_check(IntegrityDepth::kFull), "ok");
}

TEST_P(Integrity, StoredSizeThatDisagreesWithTheData) {
  auto a = open();
  const auto run = run_with_signals(*a);
  exec(*a, "UPDATE run_signals SET stored_bytes = stored_bytes + 1 WHERE name = 'a' AND run_id = " +
               std::to_string(run));
  EXPECT_EQ(a->integrity_check(),
            "1 signals whose stored_bytes differs from the size of their data");
}

TEST_P(Integrity, DataThatDoesNotDecodeIsFoundByTheFullCheck) {
  auto a = open();
  const auto run = run_with_signals(*a);
  // Seven bytes of raw float64 for 500 samples, its size recorded consistently.
  exec(*a, std::string("UPDATE run_signals SET codec = 'f64le', data = ") +
               (postgres() ? "'\\x00010203040506'::bytea" : "X'00010203040506'") +
               ", stored_bytes = 7 WHERE name = 'x' AND run_id = " + std::to_string(run));
  EXPECT_EQ(a->integrity_check(), "ok");  // the quick check reads no signal data
  const auto full = a->integrity_check(IntegrityDepth::kFull);
  EXPECT_NE(full.find("run " + std::to_string(run) + " signal x does not decode"),
            std::string::npos)
      << full;
}

TEST_P(Integrity, PostgresInvalidIndexIsReported) {
  if (!postgres()) GTEST_SKIP() << "PostgreSQL's catalog";
  auto a = open();
  run_with_signals(*a);
  // What a failed CREATE INDEX CONCURRENTLY leaves (the scratch server's role is a superuser).
  exec(*a,
       "UPDATE pg_index SET indisvalid = false WHERE indexrelid = "
       "(SELECT c.oid FROM pg_class c JOIN pg_namespace n ON n.oid = c.relnamespace "
       "WHERE n.nspname = current_schema() AND c.relname = 'runs_by_table')");
  const auto result = a->integrity_check();
  EXPECT_NE(result.find("runs_by_table is invalid"), std::string::npos) << result;
}

}  // namespace
}  // namespace shakelab::storage
