// `mpirun -n K peakcast render --distributed` (#22) against one process, through the CLI as
// users run it; skipped with the package to install when MPI or mpirun is missing.
#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>

#include <gtest/gtest.h>

#include "core/json_reader.h"
#include "dist/comm.h"
#include "dist/dist_scenes.h"
#include "io/image_io.h"
#include "test_util.h"

namespace peakcast {
namespace {

test::CliResult shell(const std::string& cmd) {
  test::CliResult r;
  FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Root is allowed (CI containers run as root); shared memory without ptrace's cross-memory
// attach, which containers often forbid.
const std::string kMpirun =
    "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none "
    "mpirun --oversubscribe";

TEST(DistributedMpi, WithoutMpiTheFlagNamesThePackages) {
  if (dist::built()) GTEST_SKIP() << "built with MPI: the refusal is for builds without it";
  test::TempDir dir;
  const test::CliResult r = test::runCli("render --size 8x8 --distributed -o " + dir.file("x.exr"));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("openmpi-bin libopenmpi-dev"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

TEST(DistributedMpi, OneToFourRanksWriteTheOneProcessImage) {
  if (!dist::built()) GTEST_SKIP() << "peakcast built without MPI (apt-get install openmpi-bin libopenmpi-dev)";
  if (shell("command -v mpirun").exitCode != 0) GTEST_SKIP() << "no mpirun on PATH (apt-get install openmpi-bin)";
  test::TempDir dir;
  test::writeVolume(dir);
  test::writeText(dir.file("s.json"), test::sceneText("peak-chord", test::kSpace1d, test::kTf1d));
  const test::CliResult one = test::runCli("render " + dir.file("s.json") + " -q --no-png -o " + dir.file("one.exr"));
  ASSERT_EQ(one.exitCode, 0) << one.output;
  Expected<Film> ref = io::readExr(dir.file("one.exr"));
  ASSERT_TRUE(ref);
  for (int k = 1; k <= 4; ++k) {
    const std::string out = dir.file("d" + std::to_string(k) + ".exr");
    const test::CliResult r = shell(kMpirun + " -n " + std::to_string(k) + " " + test::binPath() + " render " +
                                    dir.file("s.json") + " --distributed -q --no-png -o " + out);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    Expected<Film> f = io::readExr(out);
    ASSERT_TRUE(f);
    ASSERT_EQ(f->rgba.size(), ref->rgba.size());
    // Stored as float: values within 1e-12 in double round to the same float or a neighbour.
    double d = 0.0;
    for (std::size_t i = 0; i < f->rgba.size(); ++i) d = std::max(d, std::fabs(f->rgba[i] - ref->rgba[i]));
    EXPECT_LE(d, 1.2e-7) << k << " ranks";
    EXPECT_EQ(f->depth, ref->depth) << k << " ranks";
    // Each rank stored its slab: below the whole channel when split.
    const io::Json rec = io::parseJsonFile(dir.file("d" + std::to_string(k) + ".json"));
    const io::Json& ranks = rec.at("distributed").at("per_rank");
    ASSERT_EQ(ranks.size(), std::size_t(k));
    const double whole = double(test::kNx) * test::kNy * test::kNz * sizeof(float);
    for (const io::Json& r : ranks) {
      EXPECT_LE(r.at("volume_bytes").get<double>(), whole);
      if (k >= 3) EXPECT_LT(r.at("volume_bytes").get<double>(), 0.75 * whole) << k << " ranks";
    }
  }
  // A bad scene fails on every rank: exit 2, one message, nothing written.
  test::writeText(dir.file("bad.json"), "{\"peakcast\": 1, \"volume\": {\"file\": \"missing.json\"}}");
  const test::CliResult bad = shell(kMpirun + " -n 2 " + std::string(test::binPath()) + " render " + dir.file("bad.json") +
                                    " --distributed -o " + dir.file("bad.exr"));
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.exr")));
}

}  // namespace
}  // namespace peakcast
