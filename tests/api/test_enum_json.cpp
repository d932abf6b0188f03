// The API's enums read and write through their one name table (engine/enum_names.hpp,
// api/enum_json.hpp): every API table round-trips exactly, a request field naming no value is
// 422 at its pointer listing the names in table order (the text api::one_of gave), a wrong type
// is 422 too, and archived JSON naming no value (an older archive) falls back.
#include <gtest/gtest.h>

#include "../engine/enums/enum_table_checks.hpp"
#include "api/enum_json.hpp"
#include "api/enum_tables.hpp"
#include "api/identification_request.hpp"
#include "api_test_util.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

// api/enum_tables.hpp checks every table at compile time (complete, in order, distinct).

TEST(EnumJson, ApiTablesRoundTripExactly) {
  enum_checks::expect_exact_round_trip<RandomWindow>();
  enum_checks::expect_exact_round_trip<SweepLaw>();
  enum_checks::expect_exact_round_trip<RecordFormat>();
  enum_checks::expect_exact_round_trip<ConditioningMode>();
  EXPECT_STREQ(to_string(RandomWindow::kNone), "none");
  EXPECT_STREQ(to_string(SweepLaw::kLinear), "linear");
  EXPECT_STREQ(to_string(ConditioningMode::kAuto), "auto");
  // A record's conditioning.baseline is the engine's signal::Baseline, named by its one table.
  EXPECT_STREQ(enum_name(signal::Baseline::kQuadratic), "quadratic");
  EXPECT_STREQ(to_string(control::ControllerKind::kOpenLoop), "open_loop");
  EXPECT_STREQ(to_string(control::Variant::kPaper), "paper");
  EXPECT_STREQ(to_string(sysid::Estimator::kHv), "hv");
}

TEST(EnumJson, RequestFields) {
  const json body = {{"estimator", "h3"}, {"excitation", "shaped"}, {"pace", 1}, {"none", nullptr}};
  EXPECT_EQ(enum_field(body, "/excitation", sysid::ExcitationKind::kFlat),
            sysid::ExcitationKind::kShaped);
  EXPECT_EQ(enum_field(body, "/absent", sysid::Estimator::kH2), sysid::Estimator::kH2);
  EXPECT_EQ(optional_enum<rt::Pacing>(body, "/none"), std::nullopt);  // null is absent
  EXPECT_API_ERROR((void)enum_field(body, "/estimator", sysid::Estimator::kH1), 422, "/estimator");
  EXPECT_API_ERROR((void)optional_enum<rt::Pacing>(body, "/pace"), 422, "/pace");  // a number
  try {
    (void)enum_field(body, "/estimator", sysid::Estimator::kH1);
  } catch (const ApiError& e) {
    EXPECT_NE(std::string(e.what()).find("/estimator = \"h3\": expected one of h1, h2, hv, auto"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(enum_choices<control::ControllerKind>(), "fl_tvc, fl, classical, open_loop");
}

TEST(EnumJson, ArchivedValuesFallBack) {
  const json q = {{"estimator", "hv"}, {"kind", "wobbly"}, {"other", 3}};
  EXPECT_EQ(archived_enum(q, "estimator", sysid::Estimator::kH1), sysid::Estimator::kHv);
  EXPECT_EQ(archived_enum(q, "kind", sysid::ExcitationKind::kFlat), sysid::ExcitationKind::kFlat);
  EXPECT_EQ(archived_enum(q, "other", sysid::Estimator::kH2), sysid::Estimator::kH2);
  EXPECT_EQ(archived_enum(q, "missing", sysid::Estimator::kH2), sysid::Estimator::kH2);
  EXPECT_EQ(archived_enum(json::array(), "estimator", sysid::Estimator::kH2),
            sysid::Estimator::kH2);
}

}  // namespace
}  // namespace shakelab::api
