#include "dataset/json_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/input_error.h"

namespace bopeval {
namespace {

TEST(PyFloatRepr, MatchesPythonRepr) {
  EXPECT_EQ(PyFloatRepr(0.1), "0.1");
  EXPECT_EQ(PyFloatRepr(1.0), "1.0");
  EXPECT_EQ(PyFloatRepr(-1.0), "-1.0");
  EXPECT_EQ(PyFloatRepr(0.0), "0.0");
  EXPECT_EQ(PyFloatRepr(1e-05), "1e-05");
  EXPECT_EQ(PyFloatRepr(0.0001), "0.0001");
  EXPECT_EQ(PyFloatRepr(1e16), "1e+16");
  EXPECT_EQ(PyFloatRepr(1234567890123456.0), "1234567890123456.0");
  EXPECT_EQ(PyFloatRepr(0.05 + 2 * 0.05), "0.15000000000000002");
  EXPECT_EQ(PyFloatRepr(128.98002315658013), "128.98002315658013");
  EXPECT_EQ(PyFloatRepr(1.5e-10), "1.5e-10");
  EXPECT_EQ(PyFloatRepr(123.0), "123.0");
  EXPECT_EQ(PyFloatRepr(std::numeric_limits<double>::infinity()), "Infinity");
  EXPECT_EQ(PyFloatRepr(-std::numeric_limits<double>::infinity()), "-Infinity");
  EXPECT_EQ(PyFloatRepr(std::nan("")), "NaN");
}

TEST(Json, ReadsNonFiniteTokensOutsideStrings) {
  const Json j =
      ParseJsonText(R"({"a": [Infinity, -Infinity, NaN, 1.5], "s": "NaN Infinity"})", "x");
  EXPECT_TRUE(std::isinf(j["a"][0].get<double>()));
  EXPECT_GT(j["a"][0].get<double>(), 0);
  EXPECT_LT(j["a"][1].get<double>(), 0);
  EXPECT_TRUE(std::isnan(j["a"][2].get<double>()));
  EXPECT_EQ(j["a"][3].get<double>(), 1.5);
  EXPECT_EQ(j["s"].get<std::string>(), "NaN Infinity");
}

TEST(Json, MalformedJsonNamesFileAndLine) {
  try {
    ParseJsonText("[\n  {\"a\": 1},\n  {\"a\": }\n]", "f.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "f.json");
    EXPECT_EQ(e.line(), 3);
  }
}

TEST(Json, BopLayoutSortsIntKeysNumerically) {
  Json d = Json::object();
  d["10"] = 1.0;
  d["2"] = 0.5;
  EXPECT_EQ(PyDumps(d), R"({"2": 0.5, "10": 1.0})");
  Json top = Json::object();
  top["b"] = 1;
  top["a"] = Json::array({1.0, std::numeric_limits<double>::infinity()});
  EXPECT_EQ(BopJsonText(top), "{\n  \"a\": [1.0, Infinity],\n  \"b\": 1\n}");
  Json list = Json::array({d, d});
  EXPECT_EQ(BopJsonText(list), "[\n  {\"2\": 0.5, \"10\": 1.0},\n  {\"2\": 0.5, \"10\": 1.0}\n]");
  EXPECT_EQ(BopJsonText(Json::array()), "[\n]");
}

}  // namespace
}  // namespace bopeval
