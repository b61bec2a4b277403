// LDR-FLIP through flip-evaluator (eval/sweep/flip.h, docs/algorithms.md §13.1 "Perceptual"): the
// metric's fixed points, the order of a batch, and the errors of a bad file or interpreter.
// Skipped where the package is not installed, unless PEAKCAST_REQUIRE_FLIP=1 (CI).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "eval/sweep/flip.h"
#include "io/image_io.h"
#include "peakcast/image.h"
#include "test_util.h"

namespace peakcast {
namespace {

// Skips the calling test, with the reason, where flip-evaluator cannot be run.
#define SKIP_WITHOUT_FLIP()                                                         \
  do {                                                                              \
    if (const Status flipStatus = eval::flipAvailable(); !flipStatus)               \
      GTEST_SKIP() << flipStatus.message();                                         \
  } while (0)

// A 64×64 preview: red ramps along x, green along y, blue 0.5 (linear), opaque.
Film gradient() {
  Film f;
  f.resize(64, 64);
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      double* p = &f.rgba[4 * (std::size_t(y) * std::size_t(f.width) + std::size_t(x))];
      p[0] = x / 63.0;
      p[1] = y / 63.0;
      p[2] = 0.5;
      p[3] = 1.0;
    }
  return f;
}

Film uniform(int w, int h, double v) {
  Film f;
  f.resize(w, h);
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    f.rgba[4 * i + 0] = f.rgba[4 * i + 1] = f.rgba[4 * i + 2] = v;
    f.rgba[4 * i + 3] = 1.0;
  }
  return f;
}

// The gradient with an 8×8 block brightened by 0.1 (linear): a small, local error.
Film perturbed() {
  Film f = gradient();
  for (int y = 20; y < 28; ++y)
    for (int x = 30; x < 38; ++x)
      for (int c = 0; c < 3; ++c) {
        double& v = f.rgba[4 * (std::size_t(y) * 64 + std::size_t(x)) + std::size_t(c)];
        v = std::min(1.0, v + 0.1);
      }
  return f;
}

std::string png(const test::TempDir& dir, const std::string& name, const Film& f) {
  const std::string path = dir.file(name);
  const Status s = io::writePng(f, path);
  EXPECT_TRUE(s) << s.message();
  return path;
}

// Sets an environment variable for one scope, restoring the previous value (or its absence).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(Flip, AvailableWhereRequired) {
  const char* require = std::getenv("PEAKCAST_REQUIRE_FLIP");
  const Status s = eval::flipAvailable();
  if (require && std::string(require) == "1") {
    ASSERT_TRUE(s) << s.message();
  } else if (!s) {
    GTEST_SKIP() << s.message();
  }
  EXPECT_FALSE(eval::flipVersion().empty());
}

TEST(Flip, IdenticalImagesAreExactlyZero) {
  SKIP_WITHOUT_FLIP();
  test::TempDir dir;
  const std::string a = png(dir, "a.png", gradient()), b = png(dir, "b.png", gradient());
  const auto m = eval::meanFlip({{a, a}, {a, b}});
  ASSERT_TRUE(m) << m.status().message();
  ASSERT_EQ(m->size(), 2u);
  EXPECT_EQ((*m)[0], 0.0);
  EXPECT_EQ((*m)[1], 0.0);  // the same pixels in another file
}

TEST(Flip, BlackAgainstWhiteIsNearlyOne) {
  SKIP_WITHOUT_FLIP();
  test::TempDir dir;
  const std::string black = png(dir, "black.png", uniform(64, 64, 0.0));
  const std::string white = png(dir, "white.png", uniform(64, 64, 1.0));
  const auto m = eval::meanFlip({{black, white}, {white, black}});
  ASSERT_TRUE(m) << m.status().message();
  ASSERT_EQ(m->size(), 2u);
  // flip-evaluator 1.7 gives 0.96735 for every pixel (the largest colour difference, no
  // feature difference in a flat image); 0.9 leaves room for another version's constants.
  EXPECT_GT((*m)[0], 0.9);
  EXPECT_LE((*m)[0], 1.0);
  EXPECT_DOUBLE_EQ((*m)[0], (*m)[1]);  // symmetric here
}

TEST(Flip, SmallPerturbationIsSmall) {
  SKIP_WITHOUT_FLIP();
  test::TempDir dir;
  const std::string ref = png(dir, "ref.png", gradient()), test = png(dir, "test.png", perturbed());
  const std::string black = png(dir, "black.png", uniform(64, 64, 0.0));
  const std::string white = png(dir, "white.png", uniform(64, 64, 1.0));
  const auto m = eval::meanFlip({{ref, test}, {black, white}});
  ASSERT_TRUE(m) << m.status().message();
  ASSERT_EQ(m->size(), 2u);
  EXPECT_GT((*m)[0], 0.0);
  // An 8×8 block of 64×64 (1.6 % of the pixels) changed by 0.1: flip-evaluator 1.7 gives
  // 0.0068 (the error spreads a few pixels past the block's edges).
  EXPECT_LT((*m)[0], 0.05);
  EXPECT_LT((*m)[0], (*m)[1]);
}

TEST(Flip, ManyPairsInOneCallKeepTheirOrder) {
  SKIP_WITHOUT_FLIP();
  test::TempDir dir;
  const std::string ref = png(dir, "ref.png", gradient()), test = png(dir, "test.png", perturbed());
  const std::string black = png(dir, "black.png", uniform(64, 64, 0.0));
  const std::string white = png(dir, "white.png", uniform(64, 64, 1.0));
  const auto batch = eval::meanFlip({{black, white}, {ref, ref}, {ref, test}});
  ASSERT_TRUE(batch) << batch.status().message();
  ASSERT_EQ(batch->size(), 3u);
  const auto single = eval::meanFlip({{ref, test}});
  ASSERT_TRUE(single) << single.status().message();
  EXPECT_GT((*batch)[0], 0.9);
  EXPECT_EQ((*batch)[1], 0.0);
  EXPECT_EQ((*batch)[2], (*single)[0]);  // deterministic, and independent of its neighbours
  EXPECT_TRUE(eval::meanFlip({})->empty());
}

TEST(Flip, MissingOrMismatchedFileIsNamed) {
  SKIP_WITHOUT_FLIP();
  test::TempDir dir;
  const std::string ref = png(dir, "ref.png", gradient());
  const std::string missing = dir.file("no_such_image.png");
  const auto m = eval::meanFlip({{ref, ref}, {ref, missing}});
  ASSERT_FALSE(m);
  EXPECT_EQ(m.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(m.status().message().find("no_such_image.png"), std::string::npos) << m.status().message();

  const std::string small = png(dir, "small.png", uniform(32, 32, 0.5));
  const auto s = eval::meanFlip({{ref, small}});
  ASSERT_FALSE(s);
  EXPECT_EQ(s.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(s.status().message().find("small.png: is 32x32"), std::string::npos) << s.status().message();

  test::writeText(dir.file("text.png"), "not an image");
  const auto t = eval::meanFlip({{ref, dir.file("text.png")}});
  ASSERT_FALSE(t);
  EXPECT_NE(t.status().message().find("text.png: not a PNG"), std::string::npos) << t.status().message();
}

// Needs no flip-evaluator: the interpreter itself cannot be started.
TEST(Flip, MissingInterpreterIsAClearError) {
  test::TempDir dir;
  const std::string ref = png(dir, "ref.png", gradient());
  const std::string python = dir.file("no such python");
  const ScopedEnv env("PEAKCAST_PYTHON", python);
  const auto m = eval::meanFlip({{ref, ref}});
  ASSERT_FALSE(m);
  EXPECT_EQ(m.status().code(), ErrorCode::kFailure);
  const std::string& msg = m.status().message();
  EXPECT_NE(msg.find("cannot run the interpreter " + python), std::string::npos) << msg;
  EXPECT_NE(msg.find("flip_metric.py"), std::string::npos) << msg;
  EXPECT_NE(msg.find("PEAKCAST_PYTHON"), std::string::npos) << msg;
}

// The script's exit code 3 (numpy or flip_evaluator missing) becomes the install hint; a
// stand-in interpreter gives it, so this runs with or without the package.
TEST(Flip, MissingPackageSaysHowToInstall) {
  test::TempDir dir;
  const std::string ref = png(dir, "ref.png", gradient());
  const std::string python = dir.file("python");
  test::writeText(python, "#!/bin/sh\necho 'flip_metric: the Python package flip-evaluator is not installed' >&2\nexit 3\n");
  std::filesystem::permissions(python, std::filesystem::perms::owner_all);
  const ScopedEnv env("PEAKCAST_PYTHON", python);
  const auto m = eval::meanFlip({{ref, ref}});
  ASSERT_FALSE(m);
  const std::string& msg = m.status().message();
  EXPECT_NE(msg.find("flip-evaluator is not installed for " + python), std::string::npos) << msg;
  EXPECT_NE(msg.find("scripts/install-deps.sh"), std::string::npos) << msg;
}

}  // namespace
}  // namespace peakcast
