// The strict reader every config file goes through (scene/config_reader.h).
#include <gtest/gtest.h>

#include "scene/config_reader.h"
#include "scene/error.h"

namespace microsim::cfg {
namespace {

constexpr std::string_view kToolKeys[]{"kind", "radius_mm"};
constexpr std::string_view kTopKeys[]{"name", "tool", "spare_bricks", "points", "labels"};

// The message of the InputError that reading `text` with `read` throws, or "accepted".
template <typename Read>
std::string errorOf(const std::string& text, Read read) {
  const std::string source = "s.json";
  try {
    const Json j = parseObjectText(text, source);
    read(Object(j, source, "", kTopKeys));
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

std::string errorOf(const std::string& text) {
  return errorOf(text, [](const Object& o) {
    if (o.has("tool")) (void)o.child("tool", kToolKeys);
  });
}

TEST(ConfigReader, NearestKeyCountsATranspositionAsOneEdit) {
  EXPECT_EQ(nearestKey("radius_mn", kToolKeys), "radius_mm");
  EXPECT_EQ(nearestKey("knid", kToolKeys), "kind");
  constexpr std::string_view tf[]{"name", "color", "opacity", "visible"};
  EXPECT_EQ(nearestKey("opacty", tf), "opacity");
  EXPECT_EQ(nearestKey("colour", tf), "color");
  EXPECT_EQ(nearestKey("x", std::span<const std::string_view>()), "");
}

TEST(ConfigReader, UnknownKeysAreRefusedWithTheirPathAndTheNearestKey) {
  const std::string top = errorOf(R"({"spare_brickz": 5})");
  EXPECT_NE(top.find("s.json"), std::string::npos) << top;
  EXPECT_NE(top.find("field 'spare_brickz': unknown key; did you mean 'spare_bricks'?"), std::string::npos) << top;
  const std::string nested = errorOf(R"({"tool": {"radius_mn": 3}})");
  EXPECT_NE(nested.find("field 'tool.radius_mn': unknown key; did you mean 'radius_mm'?"), std::string::npos) << nested;
  EXPECT_NE(nested.find("known keys: kind, radius_mm"), std::string::npos) << nested;
  EXPECT_EQ(errorOf(R"({"name": "x", "tool": {"kind": "probe", "radius_mm": 1}})"), "accepted");
}

TEST(ConfigReader, SchemaKeyIsAcceptedAtTheTopLevelOnly) {
  EXPECT_EQ(errorOf(R"({"$schema": "../schema/scenario.schema.json"})"), "accepted");
  EXPECT_NE(errorOf(R"({"tool": {"$schema": "x"}})").find("field 'tool.$schema': unknown key"), std::string::npos);
}

TEST(ConfigReader, WrongTypesNameTheExpectedOne) {
  auto read = [](const Object& o) {
    (void)o.number("spare_bricks", 0, 10, 1);
    (void)o.text("name", "");
  };
  EXPECT_NE(errorOf(R"({"spare_bricks": "5"})", read).find("'spare_bricks': expected a number in 0..10, found a string"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"spare_bricks": 11})", read).find("'spare_bricks': 11 is outside 0..10"), std::string::npos);
  EXPECT_NE(errorOf(R"({"name": 3})", read).find("'name': expected a string, found a number"), std::string::npos);
  EXPECT_NE(errorOf(R"({"tool": 3})").find("'tool': expected an object, found a number"), std::string::npos);
  auto integer = [](const Object& o) { (void)o.integer("spare_bricks", 0, 10, 1); };
  EXPECT_NE(errorOf(R"({"spare_bricks": 2.5})", integer).find("expected an integer in 0..10, found a fraction"),
            std::string::npos);
  EXPECT_EQ(errorOf(R"({"spare_bricks": 2.0})", integer), "accepted");
  auto flag = [](const Object& o) { (void)o.flag("name", false); };
  EXPECT_NE(errorOf(R"({"name": 1})", flag).find("expected true or false"), std::string::npos);
  auto choice = [](const Object& o) { (void)o.choice("name", {"copied", "none"}, "copied"); };
  EXPECT_NE(errorOf(R"({"name": "thin"})", choice).find("'name': 'thin' is not one of copied, none"), std::string::npos);
}

TEST(ConfigReader, ArrayElementsAreNamedByIndex) {
  auto read = [](const Object& o) { (void)o.numbers("points", 3, 0, 1, "[x, y, z]"); };
  EXPECT_NE(errorOf(R"({"points": [0, 2, 0]})", read).find("field 'points[1]': 2 is outside 0..1"), std::string::npos);
  EXPECT_NE(errorOf(R"({"points": [0, 0]})", read).find("field 'points': expected [x, y, z]"), std::string::npos);
  EXPECT_NE(errorOf(R"({"points": [0, "a", 0]})", read).find("field 'points[1]': expected a number"), std::string::npos);
}

TEST(ConfigReader, LabelKeyedObjectsCheckTheirMembers) {
  constexpr std::string_view style[]{"name", "opacity"};
  std::vector<int> seen;
  auto read = [&](const Object& o) { o.eachLabel("labels", style, [&](int l, const Object&) { seen.push_back(l); }); };
  EXPECT_EQ(errorOf(R"({"labels": {"4": {"name": "brain"}, "255": {}}})", read), "accepted");
  EXPECT_EQ(seen, (std::vector<int>{255, 4}));  // JSON object order: by key text
  EXPECT_NE(errorOf(R"({"labels": {"256": {}}})", read).find("'labels.256': key must be a label number 0..255"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"labels": {"4": {"opacty": 1}}})", read).find("'labels.4.opacty': unknown key; did you mean 'opacity'?"),
            std::string::npos);
}

TEST(ConfigReader, ParseErrorsNameTheFileAndPlace) {
  const std::string e = errorOf("{\n  \"name\": \"x\",\n}");
  EXPECT_NE(e.find("s.json: not valid JSON at line 3"), std::string::npos) << e;
  EXPECT_NE(errorOf("[1, 2]").find("expected a JSON object at the top level, found an array"), std::string::npos);
  // A number beyond a double's range is bad input too, not a crash (found by fuzz_raw_sidecar).
  EXPECT_NE(errorOf(R"({"spare_bricks": 77770011698e227460})").find("s.json: not valid JSON"), std::string::npos);
}

}  // namespace
}  // namespace microsim::cfg
