// The names that cross module lines agree, so that none can drift: storage keeps its own status
// and role names (it may include neither the engine nor the API: layering is a build fact), and
// this server-level test, which sees every module, ties them to the contract's vocabulary in
// api/openapi.json, to the engine's tables and to the server's own.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "api/openapi.hpp"
#include "engine/enum_tables.hpp"
#include "server/http/http_types.hpp"
#include "server/lab/job_scheduler.hpp"
#include "storage/records.hpp"

namespace shakelab::server {
namespace {

using nlohmann::json;

// The `enum` of a property of a schema in the OpenAPI document.
std::vector<std::string> documented_enum(const char* schema, const char* property) {
  const json& s = api::openapi_document().at("components").at("schemas").at(schema);
  return s.at("properties").at(property).at("enum").get<std::vector<std::string>>();
}

// Every name of a storage enum, value by value up to `last`.
template <class E>
std::vector<std::string> storage_names(E last) {
  std::vector<std::string> out;
  for (int i = 0; i <= static_cast<int>(last); ++i)
    out.emplace_back(storage::to_string(static_cast<E>(i)));
  return out;
}

template <NamedEnum E>
std::vector<std::string> table_names() {
  std::vector<std::string> out;
  for (const auto& n : enum_names(E{})) out.emplace_back(n.name);
  return out;
}

TEST(NameTables, StorageStatusesAreTheContractsAndAgreeWithEachOther) {
  const auto runs = storage_names(storage::RunStatus::kInterrupted);
  const auto idents = storage_names(storage::IdentificationStatus::kInterrupted);
  EXPECT_EQ(runs, documented_enum("Run", "status"));
  EXPECT_EQ(idents, documented_enum("Identification", "status"));
  // The scheduler counts an identification's end as the run status of the same value
  // (lab::JobEnd), so the two lists must be one list.
  EXPECT_EQ(runs, idents);
  for (const auto& name : runs) {
    EXPECT_EQ(storage::to_string(storage::parse_run_status(name)), name);
    EXPECT_EQ(storage::to_string(storage::parse_identification_status(name)), name);
  }
}

TEST(NameTables, TheLoopsOutcomesNameTheArchivedStatuses) {
  // ArchiveWriter maps a job's rt::JobStatus to the archive's status of the same name.
  for (const auto s : {rt::JobStatus::kCompleted, rt::JobStatus::kAborted, rt::JobStatus::kFailed})
    EXPECT_NO_THROW((void)storage::parse_run_status(rt::to_string(s))) << rt::to_string(s);
  // A job's kind as the table's current_job and the counters' "type" name it.
  EXPECT_EQ(table_names<rt::JobKind>(), (std::vector<std::string>{"identification", "run"}));
}

TEST(NameTables, RolesAreTheContractsAndTheRoutersVocabulary) {
  const auto roles = storage_names(storage::Role::kEngineer);
  EXPECT_EQ(roles, documented_enum("Token", "role"));
  // http::Role counts from kNone = 0; the same roles follow in the same order.
  for (std::size_t i = 0; i < roles.size(); ++i)
    EXPECT_EQ(http::role_name(static_cast<http::Role>(i + 1)), roles[i]);
  for (const auto& name : roles) EXPECT_EQ(storage::to_string(storage::parse_role(name)), name);
}

TEST(NameTables, TheTableStateIsTheContracts) {
  EXPECT_EQ(table_names<lab::TableState>(), documented_enum("Table", "state"));
  EXPECT_EQ(table_names<lab::TableState>(), documented_enum("TelemetryState", "state"));
  EXPECT_STREQ(lab::to_string(lab::TableState::kIdentifying), "identifying");
}

}  // namespace
}  // namespace shakelab::server
