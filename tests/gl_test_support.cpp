#include "tests/gl_test_support.h"

#include <filesystem>

namespace microsim::test {

GlContext& glContext() {
  static std::unique_ptr<GlContext> ctx = GlContext::createHeadless();
  ctx->makeCurrent();  // another context (a simulator's) may have been current
  return *ctx;
}

std::string artifactDir() {
  const char* env = std::getenv("MICROSIM_TEST_ARTIFACTS");
  std::string d = env ? env : (std::filesystem::temp_directory_path() / "microsim-test-artifacts").string();
  std::filesystem::create_directories(d);
  return d;
}

void expectSimilar(const Image& actual, const Image& expected, double min_db, const std::string& name) {
  ASSERT_EQ(actual.width, expected.width);
  ASSERT_EQ(actual.height, expected.height);
  const double db = psnr(actual, expected);
  if (db >= min_db) return;
  const std::string base = artifactDir() + "/" + name;
  writePng(base + "_actual.png", actual);
  writePng(base + "_expected.png", expected);
  writePng(base + "_diff.png", diffImage(actual, expected));
  ADD_FAILURE() << name << ": PSNR " << db << " dB < " << min_db << " dB; pictures in " << base << "_*.png";
}

}  // namespace microsim::test
