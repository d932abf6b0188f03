// The run report's renderer (server/report): escaping of untrusted text, SVG plots with and
// without data, the peak-keeping decimation, and pages for runs that lack sections.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "server/report/html.hpp"
#include "server/report/report_page.hpp"
#include "server/report/svg_plot.hpp"

namespace shakelab::server::report {
namespace {

using nlohmann::json;

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(ReportHtml, EscapesMarkupQuotesAndInvalidUtf8) {
  EXPECT_EQ(escape("<script>alert('x') & \"y\"</script>"),
            "&lt;script&gt;alert(&#39;x&#39;) &amp; &quot;y&quot;&lt;/script&gt;");
  EXPECT_EQ(escape("caf\xc3\xa9"), "caf\xc3\xa9");
  EXPECT_EQ(escape("a\xff"
                   "b"),
            "a\xef\xbf\xbd"
            "b");  // U+FFFD
  EXPECT_EQ(number(0.123456789, 4), "0.1235");
  EXPECT_EQ(number(std::nan(""), 4), "n/a");
  EXPECT_EQ(number(std::optional<double>{}), "n/a");
}

TEST(ReportSvg, APlotWithoutDataSaysSoAndDrawsNoSeries) {
  Plot p;
  p.id = "empty";
  p.title = "nothing <here>";
  p.series.push_back(Series{"s", {}, {}});
  const std::string svg = render_svg(p);
  EXPECT_NE(svg.find("no data to plot"), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"series\""), 0);
  EXPECT_NE(svg.find("nothing &lt;here&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("<here>"), std::string::npos);
}

TEST(ReportSvg, SeriesAreDrawnPointByPointAndLogAxesSkipWhatTheyCannotShow) {
  Plot p;
  p.id = "log";
  p.x = {"f [Hz]", true};
  p.y = {"v", true};
  // Two of six points cannot sit on log axes (0 and a negative value), one is NaN.
  p.series.push_back(Series{"a<b", {1, 2, 0, 4, 8, 16}, {1, -1, 3, std::nan(""), 5, 6}});
  p.bands.push_back(Band{"band", {1, 10}, {0.5, 0.5}, {2, 2}});
  const std::string svg = render_svg(p);
  EXPECT_NE(svg.find("class=\"series\" data-points=\"3\""), std::string::npos) << svg;
  EXPECT_EQ(count(svg, "class=\"band\" data-points"), 1);
  EXPECT_NE(svg.find("a&lt;b"), std::string::npos);
  // Decade ticks of a log axis: 1, 2, 5, 10 within 1-16 Hz.
  for (const char* t : {">1<", ">2<", ">5<", ">10<"})
    EXPECT_NE(svg.find(t), std::string::npos) << t;
  // Every coordinate lies inside the svg's box.
  const std::regex coord(R"([ML](-?[0-9.]+),(-?[0-9.]+))");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), coord); it != std::sregex_iterator();
       ++it) {
    const double x = std::stod((*it)[1]), y = std::stod((*it)[2]);
    EXPECT_TRUE(x >= 0 && x <= p.width_px && y >= 0 && y <= p.height_px) << x << "," << y;
  }
}

TEST(ReportSvg, EnvelopeDecimationKeepsEveryBucketsExtremes) {
  std::vector<double> y(100000);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = std::sin(0.001 * static_cast<double>(i));
  y[54321] = 7.5;   // a spike one sample wide
  y[12345] = -9.0;  // and a dip
  const auto idx = envelope_indices(y, 500);
  ASSERT_EQ(idx.size(), 1000u);
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  double top = -1e9, bottom = 1e9;
  for (auto i : idx) top = std::max(top, y[i]), bottom = std::min(bottom, y[i]);
  EXPECT_EQ(top, 7.5);
  EXPECT_EQ(bottom, -9.0);
  const std::vector<double> few{3, 4, 5};
  EXPECT_EQ(envelope_indices(few, 500), (std::vector<std::size_t>{0, 1, 2}));  // short: all
}

TEST(ReportPage, VerdictWordsAreTheServersOwn) {
  EXPECT_EQ(verdict_word(json{{"status", "aborted"}, {"metrics", {{"acceptance_passed", true}}}}),
            "INCOMPLETE");  // never passes, whatever a record says
  EXPECT_EQ(verdict_word(json{{"status", "failed"}}), "INCOMPLETE");
  EXPECT_EQ(
      verdict_word(json{{"status", "completed"}, {"metrics", {{"acceptance_passed", nullptr}}}}),
      "NO CRITERIA");
  EXPECT_EQ(verdict_word(json{{"status", "completed"}, {"metrics", {{"acceptance_passed", true}}}}),
            "PASS");
  EXPECT_EQ(
      verdict_word(json{{"status", "completed"}, {"metrics", {{"acceptance_passed", false}}}}),
      "FAIL");
}

TEST(ReportPage, AnUnplayedRunWithAHostileSpecNameRendersEverySectionAsText) {
  ReportData d;
  d.run = {{"id", 7},
           {"status", "failed"},
           {"error", "pre-run 5 <b>failed</b>"},
           {"level_db", -6},
           {"request", {{"spec_id", 3}}},
           {"table_name", "bay-1"},
           {"metrics",
            {{"acceptance_passed", false},
             {"acceptance", {{"passed", false}, {"reasons", {"failed: <i>x</i>"}}}}}}};
  d.spec = {{"id", 3},
            {"name", "<script>alert(1)</script>"},
            {"spec", {{"reference", nullptr}, {"controller", {{"kind", "open_loop"}}}}}};
  d.d_ref_note = d.psd_note = "the run archived no signals (it was not played)";
  const std::string html = render_report(d, "0.1.0");
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_EQ(html.find("<i>"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("id=\"verdict-word\">INCOMPLETE<"), std::string::npos);
  EXPECT_NE(html.find("failed: &lt;i&gt;x&lt;/i&gt;"), std::string::npos);
  EXPECT_NE(html.find("the spec has no response-spectrum criterion"), std::string::npos);
  EXPECT_NE(html.find("the spec has no PSD criterion"), std::string::npos);
  EXPECT_EQ(count(html, "the run archived no signals"), 2);  // time histories, error spectrum
  EXPECT_EQ(count(html, "<svg"), 0);
  EXPECT_NE(html.find("none (open-loop drive)"), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

TEST(ReportPage, TheTrsIsPlottedInsideItsToleranceBand) {
  ReportData d;
  d.run = {{"id", 1},
           {"status", "completed"},
           {"metrics",
            {{"acceptance_passed", true},
             {"response_spectrum",
              {{"freq_hz", {1, 2, 4, 8}},
               {"required", {1, 2, 2, 1}},
               {"achieved", {1.1, 2.1, 1.9, 1.0}},
               {"ratio_min", 0.95},
               {"ratio_max", 1.1},
               {"passed", true}}}}}};
  d.spec = {
      {"name", "rs"},
      {"spec",
       {{"acceptance",
         {{"response_spectrum",
           {{"damping_ratio", 0.05}, {"lower_tolerance", -0.1}, {"upper_tolerance", 0.3}}}}}}}};
  const std::string html = render_report(d, "0.1.0");
  EXPECT_NE(html.find("id=\"plot-trs\""), std::string::npos);
  EXPECT_NE(html.find("tolerance -10/+30 %"), std::string::npos);
  EXPECT_NE(html.find("class=\"band\" data-points=\"4\""), std::string::npos);
  EXPECT_EQ(count(html, "class=\"series\" data-points=\"4\""), 2);  // RRS and TRS
  EXPECT_NE(html.find("TRS/RRS 0.95 to 1.1"), std::string::npos);
  EXPECT_NE(html.find("id=\"verdict-word\">PASS<"), std::string::npos);
}

}  // namespace
}  // namespace shakelab::server::report
