// PEER NGA .AT2 parser: both header forms on the two real records, and malformed files.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "api/at2.hpp"

namespace shakelab::api {
namespace {

std::string read_file(const std::string& name) {
  std::ifstream in(std::string(SHAKELAB_TEST_DATA_DIR) + "/" + name);
  EXPECT_TRUE(in.good()) << name;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double peak_g(const At2Record& r) {
  double m = 0.0;
  for (double a : r.accel_m_s2) m = std::max(m, std::abs(a));
  return m / kStandardGravity_m_s2;
}

TEST(At2, ElCentroOlderHeaderForm) {
  const At2Record r = parse_at2(read_file("elcentro-1940-ns.at2"));
  EXPECT_EQ(r.header_form, At2Record::HeaderForm::kOlderNumbersFirst);
  EXPECT_EQ(r.npts, 1560u);
  EXPECT_EQ(r.accel_m_s2.size(), 1560u);
  EXPECT_DOUBLE_EQ(r.dt_s, 0.02);
  EXPECT_NEAR(peak_g(r), 0.319, 0.0005);  // data README: 0.319 g
  // Second value of the file is 6.3e-3 g.
  EXPECT_DOUBLE_EQ(r.accel_m_s2[1], 6.3e-3 * 9.80665);
  EXPECT_NE(r.title.find("El Centro"), std::string::npos);
}

TEST(At2, RinaldiNewerHeaderForm) {
  const At2Record r = parse_at2(read_file("northridge-1994-rinaldi-228.at2"));
  EXPECT_EQ(r.header_form, At2Record::HeaderForm::kNewerKeyValue);
  EXPECT_EQ(r.npts, 1991u);
  EXPECT_EQ(r.accel_m_s2.size(), 1991u);
  EXPECT_DOUBLE_EQ(r.dt_s, 0.01);
  EXPECT_NEAR(peak_g(r), 0.874, 0.0005);  // data README: 0.874 g
  EXPECT_DOUBLE_EQ(r.accel_m_s2[0], -2.5560930e-03 * 9.80665);
}

const char* kHead =
    "PEER NGA STRONG MOTION DATABASE RECORD\nTest\nACCELERATION TIME SERIES IN UNITS OF G\n";

TEST(At2, CrlfLeadingDotAndTouchingFortranFields) {
  const std::string text = std::string(
      "PEER NGA STRONG MOTION DATABASE RECORD\r\nTest\r\nACCELERATION TIME SERIES IN UNITS OF G\r\n"
      "NPTS=      4, DT=   .0050 SEC\r\n 1.0E-01-2.0E-01\r\n  .5  -1\r\n\r\n");
  const At2Record r = parse_at2(text);
  EXPECT_DOUBLE_EQ(r.dt_s, 0.005);
  ASSERT_EQ(r.accel_m_s2.size(), 4u);
  EXPECT_DOUBLE_EQ(r.accel_m_s2[1], -0.2 * 9.80665);
  EXPECT_DOUBLE_EQ(r.accel_m_s2[3], -9.80665);
}

void expect_error_at_line(const std::string& text, std::size_t line, const std::string& words) {
  try {
    (void)parse_at2(text);
    ADD_FAILURE() << "no error for: " << text;
  } catch (const At2Error& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find("line " + std::to_string(line) + ": "), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(At2, MalformedFilesNameTheLine) {
  expect_error_at_line("PEER\nonly two lines\n", 3, "4-line header");
  expect_error_at_line("PEER\nx\nVELOCITY TIME SERIES IN UNITS OF CM/S\nNPTS= 1, DT= .01 SEC\n0\n",
                       3, "UNITS OF G");
  expect_error_at_line(std::string(kHead) + "NPTS 3 DT 0.01\n0 0 0\n", 4, "NPTS");
  expect_error_at_line(std::string(kHead) + "NPTS=  3, DT=  0.0 SEC\n0 0 0\n", 4, "DT");
  expect_error_at_line(std::string(kHead) + "NPTS=  0, DT=  0.01 SEC\n", 4, "NPTS");
  expect_error_at_line(std::string(kHead) + "NPTS=  3, DT=  .01 SEC\n0 0\n0 abc\n", 6,
                       "'abc' is not a number");
  expect_error_at_line(std::string(kHead) + "NPTS=  3, DT=  .01 SEC\n0 0\n0 0\n", 6,
                       "more values than NPTS");
  expect_error_at_line(std::string(kHead) + "3  0.01  NPTS, DT\n0 0\n", 5, "ends after 2");
  expect_error_at_line(std::string(kHead) + "NPTS=  2, DT=  .01 SEC\n0 nan\n", 5, "finite");
}

}  // namespace
}  // namespace shakelab::api
