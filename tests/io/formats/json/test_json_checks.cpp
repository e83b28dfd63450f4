// Key checking, suggestions, positions and typed getters of io/json_checks.
#include <gtest/gtest.h>

#include "io/formats/json/json_checks.hpp"

namespace relrad {
namespace {

TEST(EditDistance, CountsInsertionsDeletionsSubstitutionsAndSwaps) {
  EXPECT_EQ(edit_distance("radius", "radius"), 0u);
  EXPECT_EQ(edit_distance("radius_m", "radius"), 2u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("grene", "green"), 1u);  // one swap of neighbours
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

TEST(NearestName, SuggestsOnlyPlausibleTypos) {
  const std::vector<std::string> keys = {"center", "radius", "inward", "material"};
  EXPECT_EQ(nearest_name("radius_m", keys), "radius");  // prefix
  EXPECT_EQ(nearest_name("materail", keys), "material");
  EXPECT_EQ(nearest_name("colour", keys), "");
  EXPECT_EQ(nearest_name("c", {"a", "b"}), "");  // nothing in common
  EXPECT_EQ(did_you_mean("centre", keys), "; did you mean \"center\"?");
}

TEST(LineColumn, CountsFromOne) {
  const std::string text = "{\n  \"a\": 1,\n  x\n}";
  EXPECT_EQ(line_column(text, 0), "1:1");
  EXPECT_EQ(line_column(text, text.find('x')), "3:3");
  EXPECT_EQ(line_column(text, 1000), "4:2");
}

TEST(PointerAppend, EscapesAsRfc6901) {
  EXPECT_EQ(pointer_append("", "materials"), "/materials");
  EXPECT_EQ(pointer_append("/m", "a/b~c"), "/m/a~1b~0c");
  EXPECT_EQ(pointer_append("/shapes", std::size_t{3}), "/shapes/3");
}

TEST(ParseJson, AcceptsCommentsAndReportsSyntaxErrorsByLineAndColumn) {
  Diagnostics d;
  const auto ok = parse_json_text("// c\n{/* c */ \"a\": 1}", "f.json", d);
  ASSERT_TRUE(ok.has_value());
  EXPECT_EQ((*ok)["a"], 1);
  EXPECT_FALSE(d.has_errors());
  const auto bad = parse_json_text("{\n  \"a\": 1,\n  \"b\" 2\n}", "f.json", d);
  EXPECT_FALSE(bad.has_value());
  ASSERT_EQ(d.error_count(), 1);
  EXPECT_EQ(d.all()[0].file, "f.json");
  EXPECT_EQ(d.all()[0].place, "3:7");  // the "2" where ':' was expected
}

TEST(ParseJson, ReportsDuplicateKeysByPointer) {
  Diagnostics d;
  parse_json_text(R"({"s": [{"r": 1}, {"r": 1, "r": 2}], "t": {"u": [0, {"v": 1, "v": 1}]}})",
                  "f.json", d);
  ASSERT_EQ(d.error_count(), 2);
  EXPECT_EQ(d.all()[0].place, "/s/1/r");
  EXPECT_EQ(d.all()[1].place, "/t/u/1/v");
}

TEST(JsonChecker, TypedGettersReportPointerAndValue) {
  Diagnostics d;
  JsonChecker c("s.json", d);
  const nlohmann::json j = nlohmann::json::parse(
      R"({"t": -5, "n": 3, "s": "x", "v": [1, 2, 3], "w": [1, "a", 3], "b": true, "f": 2.5})");
  const JsonNode root{&j, ""};
  EXPECT_FALSE(c.number(root, "t", true, positive()).has_value());
  EXPECT_EQ(d.all().back().format(), "Error: s.json:/t: must be > 0, got -5");
  EXPECT_EQ(c.integer(root, "n", true, between(1, 4096)).value(), 3);
  EXPECT_FALSE(c.integer(root, "f", true).has_value());
  EXPECT_EQ(d.all().back().message, "must be an integer, got the number 2.5");
  EXPECT_EQ(c.string(root, "s", true).value(), "x");
  EXPECT_EQ(c.vec3(root, "v", true).value()[2], 3.0);
  EXPECT_FALSE(c.vec3(root, "w", true).has_value());
  EXPECT_EQ(d.all().back().place, "/w/1");
  EXPECT_TRUE(c.boolean(root, "b", true).value());
  EXPECT_FALSE(c.number(root, "missing", false).has_value());
  const int before = d.error_count();
  EXPECT_FALSE(c.number(root, "missing", true).has_value());
  EXPECT_EQ(d.error_count(), before + 1);
  EXPECT_EQ(d.all().back().message, "missing key \"missing\"");
}

TEST(JsonChecker, UnknownKeysSuggestTheNearest) {
  Diagnostics d;
  JsonChecker c("s.json", d);
  const nlohmann::json j = nlohmann::json::parse(R"({"shape": {"radius_m": 1, "center": [0,0,0]}})");
  c.check_keys({&j["shape"], "/shape"}, {"center", "radius"});
  ASSERT_EQ(d.error_count(), 1);
  EXPECT_EQ(d.all()[0].format(),
            "Error: s.json:/shape/radius_m: unknown key \"radius_m\"; did you mean \"radius\"?");
}

TEST(NumberBounds, Describe) {
  EXPECT_EQ(between(0.0, 1.0, false).describe(), "in [0, 1)");
  EXPECT_EQ(non_negative().describe(), ">= 0");
  EXPECT_FALSE(between(0.0, 1.0, false).contains(1.0));
  EXPECT_FALSE(any_number().contains(std::nan("")));
}

}  // namespace
}  // namespace relrad
