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
  for (const char* c : {"encode", "decode", "info", "render", "run", "timing", "encode4d", "decode4d", "play"}) {
    const auto r = runMicrosim(std::string(c) + " --help");
    EXPECT_EQ(r.exit_code, 0) << c;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << c;
  }
}

TEST(Cli, FourDCommandsReportWhatTheIssueAsks) {
  test::TempDir dir;
  auto r = runMicrosim("encode4d bolus:32:6 -o " + dir.file("b.dllo") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  for (const char* k : {"frames", "llo_bytes_total", "dllo_bytes", "raw_bytes", "changed_octants_per_frame", "encode_ms"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["frames"], 6);
  ASSERT_EQ(runMicrosim("decode4d " + dir.file("b.dllo") + " --frame 4 -o " + dir.file("f4.nii.gz")).exit_code, 0);
  r = runMicrosim("play " + dir.file("b.dllo") + " --headless --json --fps 200 --size 64x64");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  j = nlohmann::json::parse(r.output);
  for (const char* k : {"bricks_uploaded_per_frame", "bytes_uploaded_per_frame", "upload_calls_per_frame",
                        "full_upload_bytes", "apply_ms", "frame_ms"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["frames_played"], 5);
  // The bolus changes every step, so every step sends something, in fewer calls than bytes.
  EXPECT_GT(j["upload_calls_per_frame"].get<double>(), 0.0);
  EXPECT_LT(j["upload_calls_per_frame"].get<double>(), j["bytes_uploaded_per_frame"].get<double>());
  EXPECT_EQ(runMicrosim("decode4d " + dir.file("b.dllo") + " --frame 9 -o " + dir.file("x.nii")).exit_code, 2);
}

TEST(Cli, RenderReportsFrameStatistics) {
  test::TempDir dir;
  const auto r = runMicrosim("render phantom:32 -o " + dir.file("p.png") + " --size 64x64 --json --cut 100,100,180,10");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  for (const char* k : {"ms_per_frame", "octants_drawn", "bricks_resident", "texture_bytes"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(test::haveFile(dir.file("p.png")));
  EXPECT_EQ(runMicrosim("render phantom:32 -o " + dir.file("p.png") + " --hide spleen").exit_code, 2);
  EXPECT_EQ(j["proxies"], "regions");
  // Either kind of proxy; a region edge that is not a power of two is refused by name.
  const auto leaves = runMicrosim("render phantom:32 -o " + dir.file("l.png") + " --size 64x64 --json --proxies leaves");
  ASSERT_EQ(leaves.exit_code, 0) << leaves.output;
  EXPECT_EQ(nlohmann::json::parse(leaves.output)["proxies"], "leaves");
  // Without atlas borders the same bricks hold less texture; a kind it does not know is refused.
  const auto bare = runMicrosim("render phantom:32 -o " + dir.file("b.png") + " --size 64x64 --json --atlas-borders none");
  ASSERT_EQ(bare.exit_code, 0) << bare.output;
  const auto jb = nlohmann::json::parse(bare.output), jl = nlohmann::json::parse(leaves.output);
  EXPECT_EQ(jb["atlas_borders"], "none");
  EXPECT_EQ(jb["bricks_resident"], jl["bricks_resident"]);
  EXPECT_LT(jb["texture_bytes"].get<double>(), jl["texture_bytes"].get<double>());
  EXPECT_EQ(runMicrosim("render phantom:32 -o " + dir.file("b.png") + " --atlas-borders thin").exit_code, 2);
  const auto bad = runMicrosim("render phantom:32 -o " + dir.file("p.png") + " --region-edge 48");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--region-edge"), std::string::npos) << bad.output;
}

TEST(Cli, TimingWritesEveryFigure) {
  test::TempDir dir;
  const auto r = runMicrosim("timing --seconds 1 --size 64x64 --realtime off --json " + dir.file("t.json") + " --plot " +
                             dir.file("t.svg") + " --scenario " + std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir.file("t.json"));
  const auto j = nlohmann::json::parse(in);
  for (const char* k : {"period_error_us", "baseline_period_error_us", "late_ticks_over_1ms", "work_us", "edits_sent",
                        "edits_applied", "edits_lost", "cut_to_photon_ms", "frame_ms", "bytes_uploaded_per_cut",
                        "full_volume_bytes"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* q : {"p50", "p99", "p999", "max"}) EXPECT_TRUE(j["period_error_us"].contains(q)) << q;
  EXPECT_EQ(j["edits_lost"], 0);
  EXPECT_TRUE(test::haveFile(dir.file("t.svg")));
}

}  // namespace
}  // namespace microsim
