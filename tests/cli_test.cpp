#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/test_support.h"

namespace microsim {
namespace {

using test::runMicrosim;

TEST(Cli, EncodeReportsItsStatisticsAsJson) {
  test::TempDir dir;
  const auto r = runMicrosim("encode phantom:32 -o " + dir.file("p.llo") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  for (const char* k : {"dims", "padded_dims", "nodes", "voxel_leaves", "mean_leaves", "white_dropped", "llo_bytes",
                        "raw_bytes", "encode_ms", "rmse", "max_abs_error"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["rmse"], 0.0);
  EXPECT_EQ(j["raw_bytes"], 32 * 32 * 32);
}

TEST(Cli, DecodeAndInfoRoundTrip) {
  test::TempDir dir;
  ASSERT_EQ(runMicrosim("encode phantom:32 -o " + dir.file("p.llo") + " --variance 2").exit_code, 0);
  ASSERT_EQ(runMicrosim("decode " + dir.file("p.llo") + " -o " + dir.file("d.nii.gz")).exit_code, 0);
  ASSERT_EQ(runMicrosim("encode " + dir.file("d.nii.gz") + " -o " + dir.file("d.llo") + " --json").exit_code, 0);
  const auto info = runMicrosim("info " + dir.file("p.llo") + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(nlohmann::json::parse(info.output)["variance"], 2.0);
}

TEST(Cli, BadInputExitsWithTwoAndNamesTheFile) {
  test::TempDir dir;
  std::ofstream(dir.file("junk.llo")) << "junk";
  auto r = runMicrosim("info " + dir.file("junk.llo"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("junk.llo"), std::string::npos);
  r = runMicrosim("encode phantom:33 -o " + dir.file("x.llo"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("phantom:33"), std::string::npos);
  r = runMicrosim("encode /no/such.nii -o " + dir.file("x.llo"));
  EXPECT_EQ(r.exit_code, 2);
  r = runMicrosim("encode phantom:32 -o " + dir.file("x.llo") + " --min-edge 3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(test::haveFile(dir.file("x.llo")));  // nothing written on failure
  EXPECT_EQ(runMicrosim("no-such-command").exit_code, 2);
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* c : {"encode", "decode", "info"}) {
    const auto r = runMicrosim(std::string(c) + " --help");
    EXPECT_EQ(r.exit_code, 0) << c;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << c;
  }
}

}  // namespace
}  // namespace microsim
