// The work estimate (render/work_estimate.h) against what a render counts, and the interrupt
// poll inside a ray (core/interrupt.h, #24).
#include <gtest/gtest.h>

#include <numeric>

#include "core/interrupt.h"
#include "render/scene_builders.h"
#include "render/work_estimate.h"

namespace peakcast {
namespace {

using test::renderOrDie;
using test::smallDemo;

// Every pixel sampled (a 24×20 image, below the 128 × 128 subsample): rays that cross the box
// and lattice segments are counts, equal to the render's with ε_ert = 0 (no ray ends early);
// the tiles' work sums to the whole.
TEST(WorkEstimate, SmallImagesAreCountedExactly) {
  Scene s = smallDemo(24, 20, {{"render", {{"ert", 0.0}, {"dt", 0.37}, {"tile", 7}}}});
  const WorkEstimate e = estimateWork(s);
  ASSERT_TRUE(e.exact);
  EXPECT_EQ(e.rays, 24u * 20u);
  EXPECT_EQ(e.sampledRays, 24u * 20u);
  RenderStats st;
  renderOrDie(s, &st);
  EXPECT_EQ(st.terminatedEarly, 0u);
  EXPECT_EQ(e.raysHit, double(st.raysHit));
  EXPECT_EQ(e.segments, double(st.segments));
  // One TF evaluation per breakpoint: segments + 1 per ray that hits (postclass).
  EXPECT_EQ(e.tfSamples, double(st.segments + st.raysHit));
  ASSERT_EQ(e.tileWork.size(), std::size_t(4 * 3));  // ⌈24/7⌉ × ⌈20/7⌉ tiles
  const double missCost = double(e.rays) - e.raysHit;  // a miss counts one unit
  EXPECT_NEAR(std::accumulate(e.tileWork.begin(), e.tileWork.end(), 0.0), e.tfSamples + missCost, 1e-6 * e.tfSamples);
}

// Above 128 × 128 pixels the estimate scales a subsample: within 2 % of the render's counts
// on the demo at 300 × 260, and segments scale as 1/Δt.
TEST(WorkEstimate, LargeImagesAreEstimatedFromASubsample) {
  Scene s = smallDemo(300, 260, {{"render", {{"ert", 0.0}, {"dt", 0.8}, {"shading", {{"model", "none"}}}}}});
  const WorkEstimate e = estimateWork(s);
  EXPECT_FALSE(e.exact);
  EXPECT_EQ(e.sampledRays, 128u * 128u);
  RenderStats st;
  renderOrDie(s, &st);
  EXPECT_NEAR(e.raysHit / double(st.raysHit), 1.0, 0.02);
  EXPECT_NEAR(e.segments / double(st.segments), 1.0, 0.02);
  s.render.dt = 0.2;
  const WorkEstimate e4 = estimateWork(s);
  EXPECT_NEAR(e4.segments / e.segments, 4.0, 0.05);
}

// A mode that steps in TF space (S8's n per segment): the estimate follows the field's variation
// along the rays; on the demo's peak-chord at Δs 0.5 it lies within a factor 1.5 of the TF samples
// the render takes, and it grows as Δs shrinks.
TEST(WorkEstimate, TfSpaceSamplesFollowTheField) {
  Scene s = smallDemo(64, 64, {{"render", {{"mode", "peak-chord"}, {"ert", 0.0}, {"ds", 0.5}, {"dt", 0.5},
                                           {"skipping", {{"empty", false}, {"monotonic", false}}}}}});
  const WorkEstimate e = estimateWork(s);
  RenderStats st;
  renderOrDie(s, &st);
  const double ratio = e.tfSamples / double(st.samples);
  EXPECT_GT(ratio, 1.0 / 1.5) << e.tfSamples << " estimated, " << st.samples << " taken";
  EXPECT_LT(ratio, 1.5) << e.tfSamples << " estimated, " << st.samples << " taken";
  EXPECT_GT(e.tfSamples, e.segments);
  s.render.ds = 0.125;
  EXPECT_GT(estimateWork(s).tfSamples, 2.0 * e.tfSamples);
}

// The marcher polls the interrupt flag every kInterruptPollSegments segments of a ray (#24):
// one pixel whose ray has ~10^5 segments polls at least ⌊segments / K⌋ times, whatever Δt.
TEST(WorkEstimate, ARayPollsTheInterruptFlagEveryKSegments) {
  for (double dt : {1e-3, 2.5e-4}) {
    Scene s = smallDemo(1, 1, {{"render", {{"ert", 0.0}, {"dt", dt}, {"threads", 1}, {"shading", {{"model", "none"}}}}},
                               {"camera", {{"eye", {64, 64, 400}}, {"target", {64, 64, 64}}, {"up", {0, 1, 0}}}}});
    const std::uint64_t before = interruptPolls();
    RenderStats st;
    renderOrDie(s, &st);
    const std::uint64_t polls = interruptPolls() - before;
    ASSERT_EQ(st.raysHit, 1u);
    ASSERT_GT(st.segments, std::uint64_t(64 * kInterruptPollSegments));
    EXPECT_GE(polls, st.segments / std::uint64_t(kInterruptPollSegments)) << st.segments << " segments";
    EXPECT_LE(polls, st.segments / std::uint64_t(kInterruptPollSegments) + 1) << st.segments << " segments";
  }
}

// With the flag set the render stops and fails as interrupted (the poll is not only counted).
TEST(WorkEstimate, AnInterruptedRenderFailsAsInterrupted) {
  Scene s = smallDemo(2, 2, {{"render", {{"dt", 1e-3}, {"threads", 1}}}});
  requestInterrupt(SIGINT);
  Expected<Film> f = render(s);
  clearInterrupt();
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::kInterrupted);
}

}  // namespace
}  // namespace peakcast
