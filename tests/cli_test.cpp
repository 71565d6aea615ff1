#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "render/image.h"
#include "rt/record/session_file.h"
#include "rt/results/results_db.h"
#include "scene/error.h"

#include "scene/label_islands.h"
#include "scene/nifti_io.h"
#include "scene/volume_source.h"
#include "tests/spectrum.h"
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

// The frame-time governor's options: a bad value is refused before anything starts,
// with the option named (exit 2), headless too.
TEST(Cli, TheGovernorsOptionsRefuseBadValuesByName) {
  for (const std::string bad : {"--governor maybe", "--min-render-scale 0", "--min-render-scale 1.5", "--frame-rate 5",
                                "--frame-rate 1000"}) {
    const auto r = runMicrosim("run --headless --seconds 1 --realtime off " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find(bad.substr(0, bad.find(' '))), std::string::npos) << bad << ": " << r.output;
  }
}

// The render loop's rate: the scenario's display.frame_rate_hz, unless --frame-rate says.
TEST(Cli, TheFrameRateComesFromTheScenarioUnlessTheCommandLineGivesOne) {
  test::TempDir dir;
  std::ifstream in(std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find('{'), 1, R"({"display": {"frame_rate_hz": 20}, )");
  std::filesystem::create_directory(dir.file("scenarios"));
  for (const char* f : {"tissues.json", "instruments.json", "tf", "probe"})
    std::filesystem::create_symlink(std::string(MICROSIM_SOURCE_DIR) + "/config/" + f, dir.file(f));
  std::ofstream(dir.file("scenarios/s.json")) << text;
  const std::string run = "run --headless --seconds 1 --realtime off --quiet --json --scenario " + dir.file("scenarios/s.json");
  const auto own = runMicrosim(run);
  ASSERT_EQ(own.exit_code, 0) << own.output;
  EXPECT_EQ(nlohmann::json::parse(own.output.substr(own.output.find('{')))["frame_rate_hz"], 20.0);
  const auto given = runMicrosim(run + " --frame-rate 25");
  ASSERT_EQ(given.exit_code, 0) << given.output;
  EXPECT_EQ(nlohmann::json::parse(given.output.substr(given.output.find('{')))["frame_rate_hz"], 25.0);
  std::string bad = text;
  const std::string twenty = "\"frame_rate_hz\": 20";
  bad.replace(bad.find(twenty), twenty.size(), "\"frame_rate_hz\": 5");
  std::ofstream(dir.file("scenarios/bad.json")) << bad;
  const auto refused = runMicrosim("check " + dir.file("scenarios/bad.json"));
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("display.frame_rate_hz"), std::string::npos) << refused.output;
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* c : {"encode", "decode", "info", "render", "run", "timing", "encode4d", "decode4d", "play", "check"}) {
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
  EXPECT_EQ(j["proxies"], "dense");  // the default where the scan fits the texture budget
  EXPECT_EQ(j["region_edge"], 8);  // the ray bounds' blocks: a brick
  // Any kind of proxy; a region edge that is not a power of two is refused by name.
  const auto leaves = runMicrosim("render phantom:32 -o " + dir.file("l.png") + " --size 64x64 --json --proxies leaves");
  ASSERT_EQ(leaves.exit_code, 0) << leaves.output;
  EXPECT_EQ(nlohmann::json::parse(leaves.output)["proxies"], "leaves");
  // Without atlas borders the same bricks hold less texture; a kind it does not know is refused.
  const auto bare =
      runMicrosim("render phantom:32 -o " + dir.file("b.png") + " --size 64x64 --json --proxies regions --atlas-borders none");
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

// --texture-budget: under it the scan is drawn from a paged atlas, settled before the
// picture is taken; a budget the atlas cannot work in, or one the dense renderer was
// asked to fit, is refused by name.
TEST(Cli, RenderPagesTheAtlasUnderATextureBudget) {
  test::TempDir dir;
  const std::string base = "render phantom:128 --size 64x64 --frames 1 --json -o " + dir.file("p.png");
  const auto r = runMicrosim(base + " --texture-budget 5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["proxies"], "regions");
  EXPECT_EQ(j["paged"], true);
  EXPECT_LE(j["texture_bytes"].get<double>(), 5.0 * 1048576.0);
  EXPECT_GT(j["bricks_paged_in"].get<int>(), 0);
  EXPECT_EQ(j["bricks_missing"], 0);
  EXPECT_EQ(nlohmann::json::parse(runMicrosim(base).output)["paged"], false);
  const auto small = runMicrosim(base + " --texture-budget 1");
  EXPECT_EQ(small.exit_code, 2);
  EXPECT_NE(small.output.find("--texture-budget"), std::string::npos) << small.output;
  const auto dense = runMicrosim(base + " --texture-budget 5 --proxies dense");
  EXPECT_EQ(dense.exit_code, 2);
  EXPECT_NE(dense.output.find("over the texture budget"), std::string::npos) << dense.output;
  EXPECT_EQ(runMicrosim(base + " --texture-budget 0").exit_code, 2);
}

// Level of detail is on by default: a small view of the phantom (a pixel of about 4
// voxels) samples a coarser level; --lod off samples full detail; a typo is refused.
TEST(Cli, RenderSamplesACoarserLevelWhereAPixelCoversSeveralVoxels) {
  test::TempDir dir;
  const std::string base = "render phantom:128 --size 48x48 --frames 1 --json -o " + dir.file("p.png");
  const auto on = runMicrosim(base);
  ASSERT_EQ(on.exit_code, 0) << on.output;
  const auto j = nlohmann::json::parse(on.output);
  EXPECT_EQ(j["proxies"], "dense");
  EXPECT_EQ(j["lod"]["on"], true);
  EXPECT_EQ(j["lod"]["levels"], 4);
  EXPECT_EQ(j["lod"]["detail_level"], 0);
  EXPECT_GE(j["lod"]["max_level_drawn"].get<int>(), 1);
  const auto off = runMicrosim(base + " --lod off");
  ASSERT_EQ(off.exit_code, 0) << off.output;
  EXPECT_EQ(nlohmann::json::parse(off.output)["lod"]["on"], false);
  EXPECT_EQ(nlohmann::json::parse(off.output)["lod"]["max_level_drawn"], 0);
  const auto bad = runMicrosim(base + " --lod maybe");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--lod"), std::string::npos) << bad.output;
}

TEST(Cli, RenderLightsByDefaultAndRefusesABadLight) {
  test::TempDir dir;
  const std::string base = "render phantom:32 --size 48x48 --frames 1 --json -o ";
  const auto lit = runMicrosim(base + dir.file("lit.png"));
  ASSERT_EQ(lit.exit_code, 0) << lit.output;
  EXPECT_EQ(nlohmann::json::parse(lit.output)["shading"], true);
  EXPECT_EQ(nlohmann::json::parse(lit.output)["light"], "coaxial");
  const auto side = runMicrosim(base + dir.file("side.png") + " --light 60,10");
  ASSERT_EQ(side.exit_code, 0) << side.output;
  EXPECT_EQ(nlohmann::json::parse(side.output)["light"], "60,10");
  const auto off = runMicrosim(base + dir.file("off.png") + " --shading off");
  ASSERT_EQ(off.exit_code, 0) << off.output;
  EXPECT_EQ(nlohmann::json::parse(off.output)["shading"], false);
  for (const char* bad : {" --light 200,0", " --light up", " --shading maybe"}) {
    const auto r = runMicrosim(base + dir.file("x.png") + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find(std::string(bad).substr(1, 7)), std::string::npos) << r.output;
  }
}

TEST(Cli, LabelsWritesTheScenariosLabelVolumeAndItsNames) {
  test::TempDir dir;
  const std::string scenario = std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/craniotomy.json";
  const auto r = runMicrosim("labels " + scenario + " -o " + dir.file("labels.nii.gz") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  for (const char* tissue : {"skin", "skull", "brain", "tumour", "vessel"})
    EXPECT_GT(j["labels"][tissue]["voxels"].get<double>(), 0) << tissue;
  // The volume opens as NIfTI on the scan's grid and holds the same counts.
  const Volume scan = loadVolume(j["volume"].get<std::string>());
  const std::vector<uint8_t> labels = readNiftiLabels(dir.file("labels.nii.gz"), scan.dims);
  EXPECT_EQ(double(std::count(labels.begin(), labels.end(), uint8_t(5))), j["labels"]["vessel"]["voxels"].get<double>());
  // The segmentation was cleaned at load: no component of any tissue under 27 voxels is
  // left, in the written volume too (counted here, apart from the command's own count).
  EXPECT_GT(j["islands"]["merged_components"].get<double>(), 10000);  // ch2's atlas leaves many
  for (const auto& [name, left] : j["islands"]["left_under_27"].items()) EXPECT_EQ(left.get<int>(), 0) << name;
  const std::vector<size_t> islands = countLabelIslands(labels, scan.dims, 27);
  for (int l = 0; l < 256; ++l) EXPECT_EQ(islands[size_t(l)], 0u) << l;
  std::ifstream table(dir.file("labels.labels.txt"));
  const std::string text((std::istreambuf_iterator<char>(table)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"vessel\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"tumour\""), std::string::npos) << text;
  EXPECT_EQ(runMicrosim("labels " + dir.file("none.json") + " -o " + dir.file("x.nii.gz")).exit_code, 2);
}

TEST(Cli, RunStoresTheSessionAndResultsListsIt) {
  test::TempDir dir;
  const std::string db = dir.file("centre/results.sqlite");
  const std::string scenario = " --scenario " + std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json";
  const auto r = runMicrosim("run --headless --seconds 1 --realtime off --quiet --json --trainee 'T-042' --results " + db +
                             scenario);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(j["results"]["trainee"], "T-042");
  EXPECT_EQ(j["results"]["session"], 1);
  EXPECT_EQ(j["renderer"]["lod"]["levels"], 4);  // the phantom's dense scan and its mip levels
  EXPECT_EQ(j["renderer"]["lod"]["eyes_max_level"], 0);  // the microscope's close-up: full detail
  // The tray and what each instrument removed; the simulated probe renders force.
  ASSERT_EQ(j["instruments"]["tray"].size(), 2u);
  EXPECT_EQ(j["instruments"]["tray"][0]["name"], "drill");
  EXPECT_EQ(j["instruments"]["tray"][0]["law"], "abrasive");
  EXPECT_EQ(j["instruments"]["tray"][1]["name"], "aspirator");
  EXPECT_TRUE(j["instruments"]["material_removed_mm3"].is_object());
  EXPECT_TRUE(j["instruments"]["passivity_j"]["min"].is_number());
  EXPECT_EQ(j["metrics"]["safety"]["force_from_contact_model"], false);
  ASSERT_EQ(runMicrosim("results --results " + db + " --mark-expert 'T-042'").exit_code, 0);
  const auto list = runMicrosim("results --results " + db + " --trainee T-042 --json");
  ASSERT_EQ(list.exit_code, 0) << list.output;
  const auto l = nlohmann::json::parse(list.output);
  ASSERT_EQ(l["sessions"].size(), 1u);
  const auto& s = l["sessions"][0];
  EXPECT_EQ(s["trainee"], "T-042");
  EXPECT_EQ(s["expert"], true);
  EXPECT_NE(s["scenario"].get<std::string>().find("phantom.json"), std::string::npos);
  for (const char* k : {"tumour_removed_fraction", "healthy_removed_mm3", "approach_removed_mm3", "score"})
    EXPECT_TRUE(s["metrics"].contains(k)) << k;
  EXPECT_TRUE(s.contains("recording"));
  // A second trainee is placed against T-042, the expert, as percentiles, and gets
  // learning curves.
  ASSERT_EQ(runMicrosim("run --headless --seconds 1 --realtime off --quiet --trainee novice --results " + db + scenario)
                .exit_code,
            0);
  const auto novice = nlohmann::json::parse(runMicrosim("results --results " + db + " --trainee novice --json").output);
  ASSERT_EQ(novice["sessions"].size(), 1u);
  EXPECT_EQ(novice["sessions"][0]["reference_sessions"], 1);
  EXPECT_TRUE(novice["sessions"][0]["percentiles"]["score"].is_number());
  EXPECT_TRUE(l["sessions"][0]["percentiles"]["score"].is_null()) << "an expert's own sessions are not their reference";
  ASSERT_EQ(runMicrosim("results --results " + db + " --trainee novice --plot " + dir.file("curves.svg")).exit_code, 0);
  EXPECT_TRUE(test::haveFile(dir.file("curves.svg")));
  EXPECT_EQ(runMicrosim("results --results " + db + " --plot " + dir.file("x.svg")).exit_code, 2) << "whose curves?";
  const auto csv = runMicrosim("results --results " + db + " --csv");
  EXPECT_NE(csv.output.find("\n1,T-042,1,"), std::string::npos) << csv.output;
  // A target that is not a results database stops the run before it starts.
  std::ofstream(dir.file("notes.txt")) << "not a database, but text long enough to have a header of sorts";
  const auto bad = runMicrosim("run --headless --seconds 1 --realtime off --results " + dir.file("notes.txt") + scenario);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("notes.txt"), std::string::npos) << bad.output;
  EXPECT_EQ(runMicrosim("results --results 'postgresql:///x?host=" + dir.path().string() + "'").exit_code, 2)
      << "no server there";
}

// run --record, then replay: the end state bit for bit, and the session's row knows
// its recording.
// The session's sound through the command line: silent until the scripted drill
// starts, then its whine at the burr's rotation (60,000 rpm: 1000 Hz, less under load);
// the replay of the recording writes its sound on the session's clock, the same file
// every time.
TEST(Cli, TheSessionSoundsItsDrillAndItsReplayWritesTheSameSoundTwice) {
  test::TempDir dir;
  const std::string scenario = " --scenario " + std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json";
  const auto r = runMicrosim("run --headless --seconds 6 --realtime off --quiet --json --audio-out " + dir.file("live.wav") +
                             " --record " + dir.file("s.h5") + scenario);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(j["audio"]["wav"], dir.file("live.wav"));
  EXPECT_EQ(j["audio"]["played"], false);  // headless: the file alone, unless --audio on
  uint32_t rate = 0;
  const std::vector<float> live = test::readWav(dir.file("live.wav"), &rate);
  ASSERT_EQ(rate, 48000u);
  EXPECT_GT(double(live.size()) / 48000.0, 5.5);
  EXPECT_EQ(test::rms(test::segment(live, 0.0, 0.5)), 0.0) << "sound before the drill started";
  // Somewhere in the session the drill runs at its speed, its pitch pulled down at most
  // a quarter under load.
  bool drilled = false;
  for (double t = 1.0; t + 0.25 <= double(live.size()) / 48000.0 && !drilled; t += 0.5) {
    const double f = test::peakHz(test::segment(live, t, t + 0.25), 600.0, 1200.0, 4.0);
    drilled = f >= 740.0 && f <= 1004.0 && test::rms(test::segment(live, t, t + 0.25)) > 0.05;
  }
  EXPECT_TRUE(drilled) << "no drill at 750..1000 Hz in the session's sound";
  for (const char* name : {"a.wav", "b.wav"}) {
    const auto p = runMicrosim("replay " + dir.file("s.h5") + " --headless --quiet --json --audio-out " + dir.file(name));
    ASSERT_EQ(p.exit_code, 0) << p.output;
    EXPECT_GT(nlohmann::json::parse(p.output.substr(p.output.find('{')))["audio_seconds"].get<double>(), 5.5);
  }
  std::ifstream a(dir.file("a.wav"), std::ios::binary), b(dir.file("b.wav"), std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(a)), {}), std::string((std::istreambuf_iterator<char>(b)), {}));
  // Bad input: a WAV that cannot be written, a sound key with a typo, an unknown mode.
  const auto bad_wav = runMicrosim("run --headless --seconds 1 --realtime off --quiet --audio-out /nonexistent-dir/x.wav" + scenario);
  EXPECT_EQ(bad_wav.exit_code, 2) << bad_wav.output;
  EXPECT_NE(bad_wav.output.find("--audio-out: cannot write '/nonexistent-dir/x.wav'"), std::string::npos) << bad_wav.output;
  std::ifstream in(std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find('{'), 1, R"({"audio": {"volum": 0.5}, )");
  std::filesystem::create_directory(dir.file("scenarios"));
  std::ofstream(dir.file("scenarios/typo.json")) << text;
  const auto typo = runMicrosim("check " + dir.file("scenarios/typo.json"));
  EXPECT_EQ(typo.exit_code, 2) << typo.output;
  EXPECT_NE(typo.output.find("audio.volum"), std::string::npos) << typo.output;
  const auto mode = runMicrosim("run --headless --seconds 1 --realtime off --quiet --audio loud" + scenario);
  EXPECT_EQ(mode.exit_code, 2) << mode.output;
  EXPECT_NE(mode.output.find("--audio: 'loud' is not on, off or auto"), std::string::npos) << mode.output;
}

// The operating field's keys (the scenario's "bleeding", the tissues' and instruments'
// bleeding keys): a typo or a bad value stops `check` and `run` with exit 2, naming it.
TEST(Cli, BleedingKeysWithATypoOrABadValueAreRefusedByName) {
  test::TempDir dir;
  std::filesystem::create_directory(dir.file("scenarios"));
  // Beside config/'s other files, so that only the bleeding is wrong.
  for (const char* f : {"tissues.json", "instruments.json", "tf", "probe"})
    std::filesystem::create_symlink(std::string(MICROSIM_SOURCE_DIR) + "/config/" + f, dir.file(f));
  std::ifstream in(std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto scenarioWith = [&](const std::string& name, const std::string& bleeding) {
    std::string t = text;
    t.replace(t.find('{'), 1, "{\"bleeding\": " + bleeding + ", ");
    std::ofstream(dir.file("scenarios/" + name)) << t;
    return dir.file("scenarios/" + name);
  };
  const struct {
    std::string bleeding, named;
  } cases[] = {{R"({"gravty": [0, 0, -1]})", "bleeding.gravty"},
               {R"({"gravity": [0, 0, 0]})", "bleeding.gravity"},
               {R"({"step_hz": 5})", "bleeding.step_hz"},
               {R"({"irrigation_ml_per_s": -1})", "bleeding.irrigation_ml_per_s"}};
  int k = 0;
  for (const auto& c : cases) {
    const auto r = runMicrosim("check " + scenarioWith("b" + std::to_string(k++) + ".json", c.bleeding));
    EXPECT_EQ(r.exit_code, 2) << c.bleeding << ": " << r.output;
    EXPECT_NE(r.output.find(c.named), std::string::npos) << r.output;
  }
  // A tissue's: a typo, and an ooze without its most.
  std::ofstream(dir.file("t1.json")) << R"({"tissues": {"4": {"name": "brain", "ooze_ml_per_s_per_mm": 1e-4}}})";
  std::ofstream(dir.file("t2.json")) << R"({"tissues": {"9": {"name": "dura", "ooze_ml_per_s_per_mm3": 1e-4}}})";
  const auto t1 = runMicrosim("check --kind tissues " + dir.file("t1.json"));
  EXPECT_EQ(t1.exit_code, 2) << t1.output;
  EXPECT_NE(t1.output.find("ooze_ml_per_s_per_mm"), std::string::npos) << t1.output;
  const auto t2 = runMicrosim("check --kind tissues " + dir.file("t2.json"));
  EXPECT_EQ(t2.exit_code, 2) << t2.output;
  EXPECT_NE(t2.output.find("ooze_max_ml_per_s"), std::string::npos) << t2.output;
  // An instrument's: the bipolar's time on an aspirator.
  std::ofstream(dir.file("i.json")) << R"({"instruments": {"aspirator": {"law": "aspirate", "suction": 0.8, "coagulate_s": 1.5}}})";
  const auto i = runMicrosim("check --kind instruments " + dir.file("i.json"));
  EXPECT_EQ(i.exit_code, 2) << i.output;
  EXPECT_NE(i.output.find("coagulate_s"), std::string::npos) << i.output;
}

TEST(Cli, ReplayOfARecordedRunEndsWhereTheRunDid) {
  test::TempDir dir;
  const std::string db = dir.file("results.sqlite"), rec = dir.file("session.h5");
  const std::string scenario = " --scenario " + std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json";
  const auto r = runMicrosim("run --headless --seconds 3 --realtime off --quiet --json --trainee T-7 --record " + rec +
                             " --results " + db + scenario);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto live = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(live["recording"]["dropped_ticks"], 0);
  EXPECT_EQ(live["recording"]["ticks"], live["haptic_ticks"]);
  EXPECT_GT(live["edits_sent"].get<int>(), 0);
  const auto p = runMicrosim("replay " + rec + " --headless --json");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  const auto j = nlohmann::json::parse(p.output.substr(p.output.find('{')));
  for (const char* k : {"llo_checksum", "recorded_llo_checksum", "score", "recorded_score", "ticks", "recorded_ticks"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["llo_checksum"], live["llo_checksum"]);
  EXPECT_EQ(j["recorded_llo_checksum"], live["llo_checksum"]);
  EXPECT_EQ(j["score"], live["score"]["score"]);
  EXPECT_EQ(j["recorded_score"], live["score"]["score"]);
  EXPECT_EQ(j["ticks"], live["haptic_ticks"]);
  EXPECT_EQ(j["match"], true);
  EXPECT_EQ(j["trainee"], "T-7");
  const auto list = nlohmann::json::parse(runMicrosim("results --results " + db + " --json").output);
  ASSERT_EQ(list["sessions"].size(), 1u);
  EXPECT_EQ(list["sessions"][0]["recording"], std::filesystem::absolute(rec).string());
  EXPECT_EQ(list["sessions"][0]["recording_checksum"], live["recording"]["checksum"]);
  // Paced replay from a time on, and the options it refuses.
  EXPECT_EQ(runMicrosim("replay " + rec + " --headless --quiet --speed 8 --from 2.5").exit_code, 0);
  EXPECT_EQ(runMicrosim("replay " + rec + " --headless --speed 20").exit_code, 2);
  // In a real window (Xvfb in the tests): the timeline plays it to the end and ends
  // where the session did, the view's LLO with it.
  if (std::getenv("DISPLAY")) {
    // Leak checking off for this one process in the ASan build: Mesa's GLX driver, unloaded
    // when the window closes, leaves a few kB that LeakSanitizer can no longer name.
    const auto w = test::runCommand("ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" " + std::string(MICROSIM_BINARY) +
                                    " replay " + rec + " --speed 8 --exit-at-end --quiet --json");
    ASSERT_EQ(w.exit_code, 0) << w.output;
    const auto wj = nlohmann::json::parse(w.output.substr(w.output.find('{')));
    EXPECT_EQ(wj["match"], true);
    EXPECT_GT(wj["window"]["frames"].get<int>(), 0);
    EXPECT_EQ(wj["window"]["render_llo_checksum"], live["llo_checksum"]);
  }
  // A truncated copy, and something that is not a recording: exit 2, naming the file.
  const std::string cut = dir.file("cut.h5");
  std::filesystem::copy_file(rec, cut);
  std::filesystem::resize_file(cut, std::filesystem::file_size(rec) / 2);
  for (const std::string& bad : {cut, db}) {
    const auto b = runMicrosim("replay " + bad + " --headless");
    EXPECT_EQ(b.exit_code, 2) << b.output;
    EXPECT_NE(b.output.find(bad), std::string::npos) << b.output;
  }
  EXPECT_EQ(runMicrosim("run --headless --realtime off --quiet --device replay:" + cut + scenario).exit_code, 2);
  // Take over from 1.5 s into it, record that, and replay it through its origin.
  const std::string branch = dir.file("branch.h5");
  const auto b = runMicrosim("run --headless --seconds 1.5 --realtime off --quiet --results " + db + " --take-over " + rec +
                             " --at 1.5 --record " + branch);
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const auto bp = runMicrosim("replay " + branch + " --headless --json");
  EXPECT_EQ(bp.exit_code, 0) << bp.output;
  EXPECT_EQ(runMicrosim("run --headless --seconds 1 --realtime off --quiet --at 1" + scenario).exit_code, 2);
  EXPECT_EQ(runMicrosim("run --headless --seconds 1 --realtime off --quiet --take-over " + rec + " --at 99").exit_code, 2);
  // The recording as the probe of a timing run.
  const auto t = runMicrosim("timing --seconds 1 --realtime off --quiet --size 64x64 --device replay:" + rec +
                             " --results " + db + scenario);
  EXPECT_EQ(t.exit_code, 0) << t.output;
}

// A session killed with SIGKILL leaves a file that opens and holds every tick a reader
// had seen on disk before the kill.
TEST(Cli, AKilledSessionsRecordingHoldsItsTicksUpToTheKill) {
  test::TempDir dir;
  const std::string rec = dir.file("killed.h5");
  const std::string cmd = std::string(MICROSIM_BINARY) + " run --headless --seconds 120 --realtime off --quiet --results " +
                          dir.file("r.sqlite") + " --record " + rec + " --scenario " + MICROSIM_SOURCE_DIR +
                          "/config/scenarios/phantom.json";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd + " >/dev/null 2>&1").c_str(), (char*)nullptr);
    _exit(127);
  }
  // Read the file while it is written (as a SWMR reader) until the session is well in.
  size_t seen = 0;
  const bool started = test::eventually(
      [&] {
        try {
          seen = readSession(rec).ticks.size();
        } catch (const InputError&) {
          seen = 0;
        }
        return seen >= 1000;
      },
      std::chrono::seconds(60));
  if (!started) kill(pid, SIGKILL);
  ASSERT_TRUE(started) << "the session never recorded a second";
  // Two more seconds of ticks on disk, as a reader sees them; then the kill.
  size_t before_kill = seen;
  const bool more = test::eventually(
      [&] {
        try {
          before_kill = readSession(rec).ticks.size();
        } catch (const InputError&) {
        }
        return before_kill >= seen + 2000;
      },
      std::chrono::seconds(60));
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(more) << "the session stopped recording after " << before_kill << " ticks";
  ASSERT_TRUE(WIFSIGNALED(status));
  // Every tick a reader saw on disk before the kill is there after it.
  const SessionRecording r = readSession(rec);
  EXPECT_FALSE(r.summary);
  EXPECT_GE(r.ticks.size(), before_kill) << "seen " << before_kill << " before the kill";
  const auto p = runMicrosim("replay " + rec + " --headless --json");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  const auto j = nlohmann::json::parse(p.output.substr(p.output.find('{')));
  EXPECT_EQ(j["complete"], false);
  EXPECT_EQ(j["ticks_differing"], 0);
  EXPECT_EQ(j["ticks"], r.ticks.size());
}

// The same through a training centre's PostgreSQL server (the one scripts/test.sh
// starts), two stations at once.
TEST(Cli, TwoStationsStoreTheirSessionsInPostgresql) {
  const char* url = std::getenv("MICROSIM_TEST_POSTGRES");
  if (!url || !*url) {
    const char* req = std::getenv("MICROSIM_REQUIRE_POSTGRES");
    if (req && std::string(req) == "1") FAIL() << "MICROSIM_TEST_POSTGRES is not set";
    GTEST_SKIP() << "no PostgreSQL server (MICROSIM_TEST_POSTGRES unset)";
  }
  const std::string trainee = "cli-" + std::to_string(getpid());
  const std::string scenario = " --scenario " + std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json";
  const std::string run = std::string(MICROSIM_BINARY) + " run --headless --seconds 1 --realtime off --quiet --trainee " +
                          trainee + " --results '" + url + "'" + scenario + " > /dev/null";
  const auto both = test::runCommand(run + " & a=$!; " + run + " & b=$!; wait $a && wait $b");
  ASSERT_EQ(both.exit_code, 0) << both.output;
  const auto list = runMicrosim("results --results '" + std::string(url) + "' --trainee " + trainee + " --json");
  ASSERT_EQ(list.exit_code, 0) << list.output;
  const auto j = nlohmann::json::parse(list.output);
  EXPECT_EQ(j["sessions"].size(), 2u) << list.output;
  EXPECT_EQ(j["schema_version"], ResultsDb::kSchemaVersion);
  for (const auto& s : j["sessions"]) EXPECT_EQ(s["score_formula"], SessionRow::kScoreFormula);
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
                        "upload_calls_per_cut_frame", "full_volume_bytes"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* q : {"p50", "p99", "p999", "max"}) EXPECT_TRUE(j["period_error_us"].contains(q)) << q;
  EXPECT_EQ(j["edits_lost"], 0);
  // The printed summary and the plot's legend give p50, p99, p99.9, max and the late
  // ticks of both; the plot has the percentile distribution to 99.999 % and ticked axes.
  EXPECT_NE(r.output.find("haptic period error [us]    p50     p99   p99.9      max   ticks > 1 ms"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("  baseline (bare loop)"), std::string::npos) << r.output;
  std::ifstream svg_in(dir.file("t.svg"));
  const std::string svg((std::istreambuf_iterator<char>(svg_in)), std::istreambuf_iterator<char>());
  for (const char* want : {"system: p50 ", "baseline bare loop, same run: p50 ", " · p99.9 ", " ticks > 1 ms", ">99.999%<",
                           ">99.9%<", ">percentile<", "ticks per bin, log", "period error [µs], log"})
    EXPECT_NE(svg.find(want), std::string::npos) << want;
}

// A copy of a shipped config with `from` replaced by `to`, written to `path` (which
// keeps the shipped file's folder name, so relative paths and kinds still resolve).
void writeEdited(const std::string& shipped, const std::string& path, const std::string& from, const std::string& to) {
  std::ifstream in(std::string(MICROSIM_SOURCE_DIR) + "/config/" + shipped);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  std::ofstream(path) << text;
}

TEST(Cli, TyposInConfigsStopTheCommandThatReadsThem) {
  test::TempDir dir;
  const std::string cfg = std::string(MICROSIM_SOURCE_DIR) + "/config";
  // The scenario's relative paths resolve against its own folder ("../tissues.json"), so
  // the copy sits in a scenarios/ folder beside links to the shipped files.
  std::filesystem::create_directories(dir.file("scenarios"));
  for (const char* f : {"tissues.json", "instruments.json", "tf", "probe"}) std::filesystem::create_symlink(cfg + "/" + f, dir.file(f));
  writeEdited("scenarios/phantom.json", dir.file("scenarios/a.json"), "\"spare_bricks\"", "\"spare_brickz\"");
  writeEdited("scenarios/phantom.json", dir.file("scenarios/b.json"), "\"radius_mm\"", "\"radius_mn\"");
  auto r = runMicrosim("run --headless --seconds 1 --scenario " + dir.file("scenarios/a.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("a.json: field 'spare_brickz': unknown key; did you mean 'spare_bricks'?"), std::string::npos)
      << r.output;
  r = runMicrosim("run --headless --seconds 1 --scenario " + dir.file("scenarios/b.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("b.json: field 'tool.radius_mn': unknown key; did you mean 'radius_mm'?"), std::string::npos)
      << r.output;
  // An instrument not on the tray, a burr bigger than the tray holds, a typo in the
  // instrument table: each stops the run with exit 2 and the key named.
  writeEdited("scenarios/phantom.json", dir.file("scenarios/c.json"), "\"kind\": \"drill\"", "\"kind\": \"laser\"");
  r = runMicrosim("run --headless --seconds 1 --scenario " + dir.file("scenarios/c.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("c.json: field 'tool.kind': no instrument \"laser\" on the tray"), std::string::npos) << r.output;
  writeEdited("scenarios/phantom.json", dir.file("scenarios/d.json"), "\"radius_mm\": 2.0\n  },\n  \"tools\"",
              "\"radius_mm\": 3.5\n  },\n  \"tools\"");
  r = runMicrosim("run --headless --seconds 1 --scenario " + dir.file("scenarios/d.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("d.json: field 'tool.radius_mm'"), std::string::npos) << r.output;
  std::filesystem::create_directories(dir.file("typo/scenarios"));
  for (const char* f : {"tissues.json", "tf", "probe"}) std::filesystem::create_symlink(cfg + "/" + f, dir.file("typo/" + std::string(f)));
  writeEdited("instruments.json", dir.file("typo/instruments.json"), "\"stall_force_n\"", "\"stall_forec_n\"");
  writeEdited("scenarios/phantom.json", dir.file("typo/scenarios/e.json"), "\"name\"", "\"name\"");
  r = runMicrosim("run --headless --seconds 1 --scenario " + dir.file("typo/scenarios/e.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("instruments.json: field 'instruments.drill.stall_forec_n': unknown key; did you mean 'stall_force_n'?"),
            std::string::npos)
      << r.output;

  writeEdited("tf/opaque.json", dir.file("opacty.json"), "\"color\": [1.0, 0.78, 0.65]",
              "\"color\": [1.0, 0.78, 0.65], \"opacty\": 0.2");
  r = runMicrosim("render phantom:32 -o " + dir.file("p.png") + " --tf " + dir.file("opacty.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("opacty.json: field 'labels.1.opacty': unknown key; did you mean 'opacity'?"), std::string::npos)
      << r.output;
  EXPECT_FALSE(test::haveFile(dir.file("p.png")));

  // check reads each file as the simulator would, names every bad one, and exits 2.
  r = runMicrosim("check " + dir.file("scenarios/a.json") + " " + cfg + "/tf/default.json " + dir.file("opacty.json") +
                  " --kind scenario");
  EXPECT_EQ(r.exit_code, 2);
  r = runMicrosim("check " + dir.file("scenarios/a.json") + " " + dir.file("scenarios/b.json") + " " + cfg + "/tissues.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("spare_brickz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tool.radius_mn"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tissues.json: ok"), std::string::npos) << r.output;

  // devices lists what it finds, but a bad config in its folder makes it exit 2.
  std::filesystem::create_directories(dir.file("devices"));
  writeEdited("devices/microsim_usb_probe.json", dir.file("devices/usb.json"), "\"in_flight\"", "\"inflight\"");
  r = runMicrosim("devices --json --device-configs " + dir.file("devices"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("field 'inflight': unknown key; did you mean 'in_flight'?"), std::string::npos) << r.output;
}

TEST(Cli, LongCommandsShowProgressAPersonCanRead) {
  const std::string scenario = " --scenario " + std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json --size 64x64";
  // In a log (here a pipe): a plain line every 5 s with elapsed against total, the ETA
  // and the live figures, then the last line.
  auto r = runMicrosim("run --headless --seconds 6 --realtime off" + scenario);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
  size_t lines = 0;
  for (size_t at = r.output.find("\nrun: "); at != std::string::npos; at = r.output.find("\nrun: ", at + 1)) ++lines;
  if (r.output.rfind("run: ", 0) == 0) ++lines;
  EXPECT_GE(lines, 2u) << r.output;  // one after 5 s, and the last
  EXPECT_NE(r.output.find(" / 6.0 s ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(", ETA "), std::string::npos) << r.output;
  // The last line: the whole run (6 s, a little more on a loaded machine) at 100 %.
  EXPECT_NE(r.output.find("run: 6."), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" (100%), took"), std::string::npos) << r.output;
  for (const char* f : {"; edits ", ", tumour removed ", ", period error p99 "})
    EXPECT_NE(r.output.find(f), std::string::npos) << f << "\n" << r.output;
  // --quiet: none of it.
  r = runMicrosim("run --headless --seconds 6 --realtime off --quiet" + scenario);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("run: "), std::string::npos) << r.output;
  // On a terminal (script(1) gives the command a pty): one line redrawn in place.
  r = test::runCommand("script -qec \"" + std::string(MICROSIM_BINARY) + " run --headless --seconds 2 --realtime off" + scenario +
                       "\" /dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\rrun: [#"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\033[K"), std::string::npos) << r.output;
}

// An unprivileged user: no capabilities, no real-time priority, 64 KiB of lockable memory.
std::string unprivileged(const std::string& args) {
  return "sh -c 'ulimit -r 0 && ulimit -l 64 && exec setpriv --inh-caps=-all --bounding-set=-all --no-new-privs " +
         std::string(MICROSIM_BINARY) + " " + args + "'";
}

// AddressSanitizer intercepts mlockall and makes it succeed (it cannot lock its shadow
// memory), so under ASan only SCHED_FIFO can be refused.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kMlockallIntercepted = true;
#else
constexpr bool kMlockallIntercepted = false;
#endif

TEST(Cli, EnforcedRealtimeThatIsRefusedExitsWithTwoBeforeAnyThreadStarts) {
  const std::string scenario = " --scenario " + std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json --size 64x64";
  for (const std::string cmd : {"run --headless --seconds 1", "timing --seconds 1"}) {
    const auto r = test::runCommand(unprivileged(cmd + " --realtime enforce" + scenario));
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("--realtime enforce: refused: SCHED_FIFO at priority 80 ("), std::string::npos) << r.output;
    if (!kMlockallIntercepted) {
      EXPECT_NE(r.output.find(" and mlockall ("), std::string::npos) << r.output;
    }
    // Nothing ran: no haptic figures, no baseline.
    EXPECT_EQ(r.output.find("haptics:"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("period_error_us"), std::string::npos) << r.output;
  }
  // Asked for but not enforced: the same refusal is a warning, and the run goes on.
  const auto r = test::runCommand(unprivileged("run --headless --seconds 1 --realtime on" + scenario));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: real-time settings not granted ("), std::string::npos) << r.output;
  if (!kMlockallIntercepted) {
    EXPECT_NE(r.output.find("(mlockall:"), std::string::npos) << r.output;
  }
  EXPECT_NE(r.output.find("SCHED_FIFO:"), std::string::npos) << r.output;
}

TEST(Cli, RunWritesTheBlackBoxAtADeviceFaultAndSaysWhere) {
  test::TempDir dir;
  std::ofstream(dir.file("faulty.json")) << R"({"faults": {"disconnects": [[0.5, 0.2]]}, "waypoints": [
      {"position_mm": [136, 118, 200]}, {"position_mm": [136, 118, 190], "speed_mm_s": 5}]})";
  const auto r = runMicrosim("run --headless --seconds 1.5 --realtime off --scenario " + std::string(MICROSIM_SOURCE_DIR) +
                             "/config/scenarios/phantom.json --size 64x64 --probe-script " + dir.file("faulty.json") +
                             " --output " + dir.file("out"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string file = dir.file("out") + "/blackbox-001-device-fault.csv";
  EXPECT_NE(r.output.find("written to " + file + " (device fault)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("black-box dump: " + file), std::string::npos) << r.output;
  EXPECT_TRUE(test::haveFile(file));
}

TEST(Cli, TheScenariosGpioLinesAreOpenedByRunTimingAndDevices) {
  // This kernel has no gpiolib: every line fails to open, and each command says which.
  test::TempDir dir;
  const std::string cfg = std::string(MICROSIM_SOURCE_DIR) + "/config";
  std::filesystem::create_directories(dir.file("scenarios"));
  for (const char* f : {"tissues.json", "instruments.json", "tf", "probe"}) std::filesystem::create_symlink(cfg + "/" + f, dir.file(f));
  writeEdited("scenarios/phantom.json", dir.file("scenarios/gpio.json"), "\"spare_nodes\"",
              R"("gpio": {"footswitch": {"chip": "gpiochip0", "offset": 17, "active_low": true},
                         "fault": {"chip": "gpiochip0", "name": "FAULT"}}, "spare_nodes")");
  const std::string sc = " --scenario " + dir.file("scenarios/gpio.json");
  for (const std::string cmd : {"run --headless --seconds 1 --realtime off", "timing --seconds 1 --realtime off"}) {
    const auto r = runMicrosim(cmd + sc);
    EXPECT_EQ(r.exit_code, 1) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("the scenario's GPIO footswitch line (gpiochip0:17)"), std::string::npos) << r.output;
  }
  const auto r = runMicrosim("devices --json" + sc);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["gpio_lines"].size(), 2u);
  EXPECT_EQ(j["gpio_lines"][0]["role"], "footswitch");
  EXPECT_EQ(j["gpio_lines"][0]["direction"], "input");
  EXPECT_EQ(j["gpio_lines"][0]["active_low"], true);
  EXPECT_EQ(j["gpio_lines"][1]["line"], "gpiochip0:FAULT");
  EXPECT_EQ(j["gpio_lines"][1]["ok"], false);
  EXPECT_NE(j["gpio_lines"][1]["error"].get<std::string>().find("gpiochip0"), std::string::npos);
  // A line named both ways is a config error, found before anything opens.
  writeEdited("scenarios/phantom.json", dir.file("scenarios/both.json"), "\"spare_nodes\"",
              R"("gpio": {"tick": {"chip": "gpiochip0", "offset": 3, "name": "TICK"}}, "spare_nodes")");
  const auto both = runMicrosim("check " + dir.file("scenarios/both.json"));
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.output.find("field 'gpio.tick.name': give the line's offset or its name, one of them"), std::string::npos)
      << both.output;
}

TEST(Cli, CheckReadsEveryShippedConfig) {
  const std::string cfg = std::string(MICROSIM_SOURCE_DIR) + "/config";
  std::string files;
  for (const char* folder : {"scenarios", "tf", "probe", "devices"})
    for (const auto& e : std::filesystem::directory_iterator(cfg + "/" + folder)) files += " " + e.path().string();
  const auto r = runMicrosim("check" + files + " " + cfg + "/tissues.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), std::count(files.begin(), files.end(), ' ') + 1) << r.output;
}

}  // namespace
}  // namespace microsim

namespace microsim {
namespace {

// The mean absolute difference of two same-sized images over a rectangle [0..255].
double regionDifference(const Image& a, const Image& b, int x0, int y0, int x1, int y1) {
  double sum = 0.0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) sum += std::abs(int(a.pixel(x, y)[c]) - int(b.pixel(x, y)[c]));
  return sum / (3.0 * double(x1 - x0) * double(y1 - y0));
}

// Both windows, not headless, with the scripted probe; their screenshots, sizes and
// titles; the HUD and console drawn (against --no-hud); the other layouts and stereo
// modes. Real GLFW windows on the X server the test runs under (Xvfb in CI).
TEST(Cli, RunShowsTheMicroscopeAndTheConsoleInTwoWindows) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X server (the test command runs these under xvfb-run)";
  test::TempDir dir;
  // Leak checking off in the ASan build for these processes: Mesa's GLX driver,
  // unloaded when the windows close, leaves a few kB LeakSanitizer cannot name.
  const std::string run = "ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" " + std::string(MICROSIM_BINARY) +
                          " run --device sim --seconds 4 --realtime off --quiet --json --results " + dir.file("r.db");
  auto shots = [&](const std::string& name, const std::string& extra) {
    const auto r = test::runCommand(run + " --screenshot " + dir.file(name) + " " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output.substr(r.output.find('{')));
  };
  const auto j = shots("hud", "");
  ASSERT_EQ(j["windows"].size(), 2u);
  EXPECT_EQ(j["windows"][0]["title"].get<std::string>().rfind("microsim", 0), 0u);
  EXPECT_EQ(j["windows"][1]["title"].get<std::string>().rfind("microsim", 0), 0u);
  EXPECT_EQ(j["windows"][0]["width"], 2 * 640);  // the default: 640x640 an eye, side by side
  EXPECT_EQ(j["windows"][0]["height"], 640);
  EXPECT_EQ(j["windows"][1]["width"], 1280);
  EXPECT_EQ(j["windows"][1]["height"], 720);
  EXPECT_GT(j["frames"].get<int>(), 1);
  const Image micro = readPng(dir.file("hud/microscope.png")), console = readPng(dir.file("hud/console.png"));
  EXPECT_EQ(micro.width, 1280);
  EXPECT_EQ(micro.height, 640);
  EXPECT_EQ(console.width, 1280);
  EXPECT_EQ(console.height, 720);
  shots("bare", "--no-hud");
  const Image micro_bare = readPng(dir.file("bare/microscope.png")), console_bare = readPng(dir.file("bare/console.png"));
  // The HUD in each eye's top left corner, the console's panels right of its view.
  EXPECT_GT(regionDifference(micro, micro_bare, 8, 8, 200, 40), 10.0);
  EXPECT_GT(regionDifference(micro, micro_bare, 648, 8, 840, 40), 10.0);
  EXPECT_GT(regionDifference(console, console_bare, 760, 0, 1280, 300), 5.0);
  // Every size asked for; one window in the single layout; red-cyan in one eye's width.
  // These and the refusals on the phantom: the windows are what is tested, and ch2's
  // encode (seconds each under ASan) was most of this test's time.
  const std::string phantom = " --scenario " + std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/phantom.json";
  const auto s = shots("sized", "--eye-size 320x240 --console-size 800x600 --stereo anaglyph" + phantom);
  EXPECT_EQ(s["windows"][0]["width"], 320);
  EXPECT_EQ(s["windows"][0]["height"], 240);
  EXPECT_EQ(s["windows"][1]["width"], 800);
  EXPECT_EQ(s["windows"][1]["height"], 600);
  const auto one = shots("single", "--layout single --eye-size 256x256 --console-size 640x480 --stereo mono" + phantom);
  ASSERT_EQ(one["windows"].size(), 1u);
  EXPECT_EQ(one["windows"][0]["width"], 256 + 640);
  EXPECT_EQ(one["screenshots"].size(), 1u);
  // Quad-buffered stereo where the driver has no stereo visual (llvmpipe): a clear refusal.
  const auto q = test::runCommand(run + phantom + " --stereo quad");
  EXPECT_NE(q.exit_code, 0);
  EXPECT_NE(q.output.find("quad-buffered"), std::string::npos) << q.output;
  EXPECT_EQ(test::runCommand(run + " --stereo red").exit_code, 2);
  EXPECT_EQ(test::runCommand(run + " --eye-size 10x10").exit_code, 2);
  const auto m = test::runCommand(run + phantom + " --console-monitor 7");
  EXPECT_NE(m.exit_code, 0);
  EXPECT_NE(m.output.find("monitor 7"), std::string::npos) << m.output;
  // The timing test through the real windows: timing's keys, and the frame rate.
  const std::string tj = dir.file("timing.json");
  const auto t = test::runCommand("ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" " + std::string(MICROSIM_BINARY) +
                                  " timing --window --seconds 4 --realtime off --quiet --json " + tj + " --results " +
                                  dir.file("r.db"));
  ASSERT_EQ(t.exit_code, 0) << t.output;
  std::ifstream in(tj);
  const nlohmann::json tw = nlohmann::json::parse(in);
  for (const char* key : {"fps", "cut_to_photon_ms", "period_error_us", "baseline_period_error_us", "frames", "windows"})
    EXPECT_TRUE(tw.contains(key)) << key;
  EXPECT_GT(tw["frames"].get<int>(), 0);  // a few even under ASan in 4 s
  EXPECT_GT(tw["fps"].get<double>(), 0.0);
  EXPECT_EQ(tw["windows"].size(), 2u);
}

}  // namespace
}  // namespace microsim
