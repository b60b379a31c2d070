// The strict JSON reader, the suggestions and the CSV reader, in process.
#include <gtest/gtest.h>

#include "csv.h"
#include "errors.h"
#include "json_reader.h"
#include "suggest.h"
#include "trace_csv.h"

namespace stickslip::cli {
namespace {

// Runs `f`, expects an InputError, returns "location: message".
template <typename F>
std::string InputErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.location() + ": " + e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(EditDistance, CountsInsertionsDeletionsSubstitutions) {
  EXPECT_EQ(EditDistance("mu", "mu"), 0);
  EXPECT_EQ(EditDistance("muu", "mu"), 1);
  EXPECT_EQ(EditDistance("rtoll", "rtol"), 1);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("", "abc"), 3);
}

TEST(ClosestMatch, SuggestsPlausibleTyposOnly) {
  const std::vector<std::string> keys = {"mu", "mu_static", "m", "t_a", "sample_interval"};
  EXPECT_EQ(ClosestMatch("muu", keys), "mu");
  EXPECT_EQ(ClosestMatch("MU", keys), "mu");
  EXPECT_EQ(ClosestMatch("mu_statc", keys), "mu_static");
  EXPECT_EQ(ClosestMatch("sample", keys), "sample_interval");  // a prefix
  EXPECT_EQ(ClosestMatch("voltage_profile", keys), "");        // nothing close
  EXPECT_EQ(ClosestMatch("t", {"v", "time"}), "");  // every character replaced
}

TEST(ParseJsonText, MalformedJsonIsLocatedByLineAndColumn) {
  const std::string text = "{\n  \"a\": 1,\n  \"b\": }\n";
  const std::string e = InputErrorOf([&] { ParseJsonText(text, "x.json"); });
  EXPECT_EQ(e.rfind("x.json:3:8: invalid JSON: ", 0), 0u) << e;
}

TEST(ParseJsonText, DuplicateKeysAreRejectedAtEveryDepth) {
  EXPECT_NE(InputErrorOf([] { ParseJsonText(R"({"a": {"b": 1, "b": 2}})", "x"); })
                .find("duplicate key \"b\""),
            std::string::npos);
  // The same key in two different objects is fine.
  EXPECT_NO_THROW(ParseJsonText(R"({"a": {"b": 1}, "c": {"b": 2}})", "x"));
}

TEST(JsonObject, UnknownKeyIsReportedWithTheClosestAskedKey) {
  const Json j = Json::parse(R"({"rtol": 1e-8, "atoll": 1e-9})");
  JsonObject o(j, "solver");
  double rtol = 0, atol = 0;
  o.ReadNumber("rtol", &rtol);
  o.ReadNumber("atol", &atol);  // absent, but a valid key
  const std::string e = InputErrorOf([&] { o.CheckNoUnknownKeys(); });
  EXPECT_NE(e.find("unknown key \"atoll\" in \"solver\" (did you mean \"atol\"?)"),
            std::string::npos)
      << e;
}

TEST(JsonObject, TypeErrorsNameTheDottedFieldAndShowTheValue) {
  const Json j = Json::parse(R"({"rtol": "small", "n": 1.5, "v": [1, "x"]})");
  JsonObject o(j, "solver");
  double x = 0;
  long n = 0;
  std::vector<double> v;
  EXPECT_NE(InputErrorOf([&] { o.ReadNumber("rtol", &x); })
                .find("field \"solver.rtol\" must be a number, got \"small\""),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { o.ReadInteger("n", &n, 0, 10); })
                .find("field \"solver.n\" must be an integer, got 1.5"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { o.ReadNumberArray("v", &v); })
                .find("field \"solver.v[1]\" must be a number, got \"x\""),
            std::string::npos);
}

TEST(JsonObject, AcceptsIntegralFloatsAsIntegers) {
  const Json j = Json::parse(R"({"n": 1e6})");
  JsonObject o(j, "");
  long n = 0;
  EXPECT_TRUE(o.ReadInteger("n", &n, 0, 10000000));
  EXPECT_EQ(n, 1000000);
}

TEST(Csv, ReadsNamedColumnsSkippingCommentsAndBlankLines) {
  const CsvColumns c = ParseCsvColumns(
      "# made by hand\r\n\"t\", v ,extra\r\n0, 1.5, a\r\n\r\n0.5,+2,b\r\n1,-1e-3,c\r\n",
      {"v", "t"}, "v.csv");
  ASSERT_EQ(c.data.size(), 2u);
  EXPECT_EQ(c.data[0], (std::vector<double>{1.5, 2.0, -1e-3}));
  EXPECT_EQ(c.data[1], (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(c.lines, (std::vector<int>{3, 5, 6}));
}

TEST(Csv, RejectsMissingColumnWithSuggestion) {
  const std::string e =
      InputErrorOf([] { ParseCsvColumns("time,v\n0,1\n", {"t", "v"}, "v.csv"); });
  EXPECT_EQ(e, "v.csv:1: no column \"t\" in the header (expected one of \"time\", \"v\")");
}

TEST(Csv, RejectsNonFiniteAndNonNumericFields) {
  for (const std::string bad : {"nan", "NaN", "inf", "-inf", "1e999", "abc", "1.5x", ""}) {
    SCOPED_TRACE(bad);
    const std::string e = InputErrorOf(
        [&] { ParseCsvColumns("t,v\n0,1\n1," + bad + "\n", {"t", "v"}, "v.csv"); });
    EXPECT_EQ(e.rfind("v.csv:3: column \"v\": \"" + bad + "\" is not a finite number", 0), 0u)
        << e;
  }
}

TEST(Csv, RejectsRowsWithTheWrongNumberOfFields) {
  const std::string e =
      InputErrorOf([] { ParseCsvColumns("t,v\n0,1\n1,2,3\n", {"t", "v"}, "v.csv"); });
  EXPECT_NE(e.find("v.csv:3: expected 2 comma-separated fields"), std::string::npos) << e;
}

TEST(TraceCsv, TimesMayStartBeforeZeroAndRoundTrip) {
  // The time column is the recorder's clock: the simulation's t = 0 is the
  // job's time_origin (by default the first sample), so a record may start
  // at any time, negative included. The text is the input the CSV reader's
  // fuzzer reduced this to (an ignored column "an" with a non-number).
  const identify::Trace trace = ParseTraceCsv("t,current,an\n-3200,1,.086n", "t.csv", {});
  EXPECT_EQ(trace.t, (std::vector<double>{-3200.0}));
  EXPECT_EQ(trace.current, (std::vector<double>{1.0}));
  EXPECT_FALSE(trace.has_angle());
  const identify::Trace again = ParseTraceCsv(TraceToCsv(trace), "again.csv", {});
  EXPECT_EQ(again.t, trace.t);
  EXPECT_EQ(again.current, trace.current);
}

TEST(FormatNumber, RoundTripsExactly) {
  for (double x : {0.1, 1.0 / 3.0, 2.831e-7, -1e300, 6.02214076e23}) {
    EXPECT_EQ(std::stod(FormatNumber(x)), x);
  }
  EXPECT_EQ(FormatNumber(0.57), "0.57");
}

}  // namespace
}  // namespace stickslip::cli
