// Sharded sweeps (eval/sweep/shard.h, cache_lock.h): the cost-balanced assignment, shards merged
// into the one-process sweep's rows, the merge's refusals, resumed shards, the truth-cache lock,
// `--shard` on the command line, and the mpirun form.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "core/interrupt.h"
#include "dist/comm.h"
#include "eval/sweep/cache_lock.h"
#include "eval/sweep/ground_truth.h"
#include "eval/sweep/results_table.h"
#include "eval/sweep/shard.h"
#include "eval/sweep/sweep.h"
#include "test_util.h"

namespace peakcast::eval {
namespace {

namespace fs = std::filesystem;
using io::Json;

// The scene of sweep_test.cpp: a sphere field with a soft 1-D TF, 10×8 pixels.
const char* kScene = R"({"peakcast": 1,
  "volume": {"generator": "sphere", "dims": [17, 17, 17], "centre": [8, 8, 8]},
  "tf_space": [{"channel": "value", "range": [0, 1]}],
  "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.4], "sigma": [0.08], "height": 0.4, "color": [1, 0.6, 0.2]}]},
  "camera": {"eye": [40, 30, 25], "target": [8, 8, 8], "up": [0, 0, 1], "fov_deg": 30, "size": [10, 8]},
  "render": {"mode": "postclass"}})";

/// Six configurations (postclass and peak-chord at Δt 1, 2, 4) and one mode that cannot render
/// the scene (peak-dda on the analytic TF: not applicable).
std::string writeSpec(const test::TempDir& dir, const Json& extra = Json::object()) {
  test::writeText(dir.file("scene.json"), kScene);
  Json spec{{"peakcast_sweep", 1}, {"name", "t"}, {"scenes", {"scene.json"}},
            {"modes", {"postclass", "peak-chord", "peak-dda"}}, {"dt", {1.0, 2.0, 4.0}},
            {"dt_by_mode", {{"peak-dda", {2.0}}}}, {"repeats", 1}, {"warmup", 0},
            {"ground_truth", {{"bound", 1e-5}}}};
  spec.merge_patch(extra);
  test::writeText(dir.file("spec.json"), spec.dump());
  return dir.file("spec.json");
}

SweepSpec loadSpec(const std::string& path) {
  Expected<SweepSpec> s = loadSweepSpec(path);
  EXPECT_TRUE(s.hasValue()) << s.status().message();
  return s.hasValue() ? *s : SweepSpec{};
}

/// One shard I/N of `spec` into `out`, sharing the truth cache `cache`.
Status runShard(const SweepSpec& spec, const std::string& out, int index, int count, const std::string& cache,
                long long stopAfter = -1) {
  SweepRunOptions o;
  o.shard = SweepShard{index, count};
  o.gtCache = cache;
  o.stopAfterRows = stopAfter;
  Expected<SweepSummary> r = runSweep(spec, out, o);
  return r ? Status() : r.status();
}

std::vector<ResultRow> rowsOf(const std::string& dir) {
  Expected<std::vector<ResultRow>> rows = readResults((fs::path(dir) / "results.csv").string());
  EXPECT_TRUE(rows.hasValue()) << rows.status().message();
  return rows.hasValue() ? *rows : std::vector<ResultRow>{};
}

/// A row as results.csv writes it, its wall-clock columns (time_*, table_s, samples_per_s) zeroed.
std::string withoutTiming(ResultRow r) {
  r.timeMedian = r.timeMin = r.timeMax = r.tableSeconds = r.samplesPerSecond = 0.0;
  return formatRow(r);
}

Json readJson(const std::string& path) { return Json::parse(test::readText(path)); }

// The assignment: every configuration in exactly one shard, max load ≤ min load + the largest
// cost (greedy longest-first), the same on every call; equal costs go by key.
TEST(Shard, AssignmentIsDisjointCompleteAndBalanced) {
  std::vector<std::string> keys;
  std::vector<std::uint64_t> cost;
  std::uint64_t x = 12345;
  for (int i = 0; i < 57; ++i) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;  // seeded LCG
    keys.push_back(std::string("k").append(std::to_string(i)));
    cost.push_back(1 + (x >> 40) % 1000);
  }
  for (int count : {1, 2, 3, 7, 57, 80}) {
    const ShardAssignment a = assignShards(keys, cost, count);
    ASSERT_EQ(a.shardOf.size(), keys.size());
    ASSERT_EQ(a.load.size(), std::size_t(count));
    std::vector<std::uint64_t> load(std::size_t(count), 0);
    for (std::size_t i = 0; i < keys.size(); ++i) {
      ASSERT_GE(a.shardOf[i], 0);
      ASSERT_LT(a.shardOf[i], count);
      load[std::size_t(a.shardOf[i])] += cost[i];
    }
    EXPECT_EQ(load, a.load);
    const std::uint64_t largest = *std::max_element(cost.begin(), cost.end());
    EXPECT_LE(*std::max_element(load.begin(), load.end()), *std::min_element(load.begin(), load.end()) + largest)
        << count << " shards";
    EXPECT_EQ(assignShards(keys, cost, count).shardOf, a.shardOf);
  }
  // Equal costs: by key, each to the least-loaded, lowest-index shard.
  const ShardAssignment ties = assignShards({"c", "a", "b", "d"}, {5, 5, 5, 5}, 2);
  EXPECT_EQ(ties.shardOf, (std::vector<int>{0, 0, 1, 1}));  // a→0, b→1, c→0, d→1
  // Largest first: 9 alone, then 5 + 4 beside it.
  EXPECT_EQ(assignShards({"a", "b", "c"}, {4, 9, 5}, 2).shardOf, (std::vector<int>{1, 0, 1}));
}

TEST(Shard, ParseShardTakesIOverNOnly) {
  ASSERT_TRUE(parseShard("2/3"));
  EXPECT_EQ(parseShard("2/3")->index, 2);
  EXPECT_EQ(parseShard("2/3")->count, 3);
  EXPECT_TRUE(parseShard("1/1"));
  for (const char* bad : {"0/3", "4/3", "x", "1/0", "", "/3", "2/", "1/3/4", "-1/3", "1.5/3", " 1/3", "1/9999999"}) {
    Expected<SweepShard> s = parseShard(bad);
    ASSERT_FALSE(s) << bad;
    EXPECT_EQ(s.status().code(), ErrorCode::kBadInput) << bad;
    EXPECT_NE(s.status().message().find("--shard"), std::string::npos) << s.status().message();
  }
}

// Shards 1/3, 2/3, 3/3 share one truth cache, write only their rows (no report), and merged give
// the one-process sweep's rows in its order, every column equal but the wall-clock ones; the
// merge writes what the one-process sweep writes.
TEST(Shard, MergedShardsEqualTheOneProcessSweep) {
  test::TempDir dir;
  const SweepSpec spec = loadSpec(writeSpec(dir));
  ASSERT_TRUE(runSweep(spec, dir.file("one"), SweepRunOptions{}));
  const std::vector<ResultRow> one = rowsOf(dir.file("one"));
  ASSERT_EQ(one.size(), 6u);

  std::set<std::string> keys;
  std::size_t assigned = 0;
  Json costPerShard;
  for (int i = 1; i <= 3; ++i) {
    const std::string out = dir.file("s" + std::to_string(i));
    ASSERT_TRUE(runShard(spec, out, i, 3, dir.file("gt_cache"))) << i;
    EXPECT_FALSE(fs::exists(out + "/report.md"));  // the post-row phase is the merge's
    EXPECT_FALSE(fs::exists(out + "/claims.md"));
    const Json sj = readJson(out + "/shard.json");
    EXPECT_EQ(sj["index"], i);
    EXPECT_EQ(sj["count"], 3);
    EXPECT_EQ(sj["spec_hash"], specHash(spec));
    if (i == 1) costPerShard = sj["cost_per_shard"];
    EXPECT_EQ(sj["cost_per_shard"], costPerShard);  // every shard computed the same assignment
    for (const Json& k : sj["keys"]) keys.insert(k.get<std::string>());
    assigned += sj["keys"].size();
    for (const ResultRow& r : rowsOf(out)) EXPECT_NE(std::find(sj["keys"].begin(), sj["keys"].end(), r.key), sj["keys"].end());
  }
  // The union is the expansion, disjoint (peak-dda's key included: not applicable, listed).
  std::set<std::string> expansion;
  for (const SweepConfig& c : expandSweep(spec)) expansion.insert(c.key());
  EXPECT_EQ(keys, expansion);
  EXPECT_EQ(assigned, expansion.size());
  // Balanced by estimated cost: the largest shard exceeds the smallest by at most one configuration.
  std::uint64_t largest = 0;
  for (int i = 1; i <= 3; ++i) {
    const Json sj = readJson(dir.file("s" + std::to_string(i)) + "/shard.json");
    for (const Json& c : sj["costs"]) largest = std::max(largest, c.get<std::uint64_t>());
  }
  EXPECT_GT(largest, 0u);
  std::vector<std::uint64_t> load = costPerShard.get<std::vector<std::uint64_t>>();
  EXPECT_LE(*std::max_element(load.begin(), load.end()), *std::min_element(load.begin(), load.end()) + largest)
      << costPerShard.dump();
  // Each truth was computed once: the shared cache has one entry of each, and no lock is left.
  int truths = 0;
  for (const auto& e : fs::directory_iterator(dir.file("gt_cache"))) {
    EXPECT_NE(e.path().extension(), ".lock") << e.path();
    truths += e.path().extension() == ".exr" ? 1 : 0;
  }
  EXPECT_EQ(truths, 2);  // the ground truth and the feature truth

  Expected<MergeSummary> m = mergeShards({dir.file("s3"), dir.file("s1"), dir.file("s2")}, dir.file("merged"), {});
  ASSERT_TRUE(m) << m.status().message();
  EXPECT_EQ(m->shards, 3);
  EXPECT_EQ(m->rows, 6u);
  EXPECT_EQ(m->notApplicable, 1u);
  const std::vector<ResultRow> merged = rowsOf(dir.file("merged"));
  ASSERT_EQ(merged.size(), one.size());
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(withoutTiming(merged[i]), withoutTiming(one[i])) << i;
  for (const char* f : {"report.md", "claims.md", "segment_stats.json", "ambiguity.json", "one_segment.json",
                        "spec.json", "figures/scene_mosaic.png"})
    EXPECT_TRUE(fs::exists(dir.file("merged") + "/" + f)) << f;
  EXPECT_EQ(readJson(dir.file("merged/not_applicable.json")), readJson(dir.file("one/not_applicable.json")));
  EXPECT_EQ(test::countFiles(dir.file("merged/images")), test::countFiles(dir.file("one/images")));
  EXPECT_EQ(test::countFiles(dir.file("merged/ground_truth")), test::countFiles(dir.file("one/ground_truth")));
  EXPECT_EQ(readJson(dir.file("merged/segment_stats.json")).size(), readJson(dir.file("one/segment_stats.json")).size());
  // Merged again into the same place: allowed (merged.json says it is a merge).
  EXPECT_TRUE(mergeShards({dir.file("s1"), dir.file("s2"), dir.file("s3")}, dir.file("merged"), {}));
  // The costs do not depend on the thread count.
  io::VolumeCache volumes;
  SweepSpec two = spec;
  two.threads = 2;
  Expected<std::vector<std::uint64_t>> costs1 = estimateSweepCosts(spec, expandSweep(spec), &volumes),
                                       costs2 = estimateSweepCosts(two, expandSweep(two), &volumes);
  ASSERT_TRUE(costs1 && costs2);
  EXPECT_EQ(*costs1, *costs2);
}

// The merge refuses, naming the directory and what differs: a missing or repeated shard, another
// N, another spec, an unfinished shard (how many rows, the command that resumes it), truths that
// disagree, and an output inside a shard. A stopped shard resumes where it stopped.
TEST(Shard, MergeRefusesAndAStoppedShardResumes) {
  test::TempDir dir;
  const SweepSpec spec = loadSpec(writeSpec(dir));
  const std::string cache = dir.file("gt_cache");
  for (int i = 1; i <= 3; ++i) ASSERT_TRUE(runShard(spec, dir.file("s" + std::to_string(i)), i, 3, cache));
  // Refused as bad input saying `says`, and `out`'s results.csv untouched.
  const auto refused = [&](const std::vector<std::string>& dirs, const std::string& out, const std::string& says) {
    const std::string csv = (fs::path(out) / "results.csv").string();
    const std::string before = fs::exists(csv) ? test::readText(csv) : "(none)";
    Expected<MergeSummary> m = mergeShards(dirs, out, {});
    ASSERT_FALSE(m) << says;
    EXPECT_EQ(m.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(m.status().message().find(says), std::string::npos) << m.status().message();
    EXPECT_EQ(fs::exists(csv) ? test::readText(csv) : "(none)", before) << says;
  };
  const std::string s1 = dir.file("s1"), s2 = dir.file("s2"), s3 = dir.file("s3");
  refused({s1, s2}, dir.file("m"), "shards missing: 3/3");
  refused({s1, s2, s3, s2}, dir.file("m"), "shard 2/3 is given twice");
  // Another N: shard 1/2 of the same spec (stopped before any row).
  ASSERT_TRUE(runShard(spec, dir.file("half"), 1, 2, cache, 0));
  refused({s1, s2, s3, dir.file("half")}, dir.file("m"), "different N");
  // Another spec: the same scene at another repeat count.
  {
    test::TempDir other;
    const SweepSpec spec2 = loadSpec(writeSpec(other, Json{{"repeats", 2}}));
    ASSERT_TRUE(runShard(spec2, other.file("s3"), 3, 3, cache, 0));
    refused({s1, s2, other.file("s3")}, dir.file("m"), "/repeats");
  }
  // Into a shard's own directory (or below it).
  refused({s1, s2, s3}, s2, "is shard 2/3's directory");
  refused({s1, s2, s3}, s2 + "/sub", "is shard 2/3's directory");

  // A shard stopped after one row: refused, naming it, the missing rows and the resume command.
  const std::string part = dir.file("p2");
  ASSERT_TRUE(runShard(spec, part, 2, 3, cache, 1));
  ASSERT_EQ(rowsOf(part).size(), 1u);
  const std::size_t keys2 = readJson(s2 + "/shard.json")["keys"].size();
  ASSERT_GE(keys2, 2u);
  refused({s1, part, s3}, dir.file("m"), part + ": shard 2/3 is unfinished: " + std::to_string(keys2 - 1) + " of its " +
                                             std::to_string(keys2) + " rows are missing");
  refused({s1, part, s3}, dir.file("m"), "resume it with: peakcast sweep " + dir.file("spec.json") + " -o " + part +
                                             " --shard 2/3 --gt-cache " + cache);
  // Resumed: its first row is kept, the rest are added, and it merges.
  const ResultRow kept = rowsOf(part)[0];
  ASSERT_TRUE(runShard(spec, part, 2, 3, cache));
  const std::vector<ResultRow> resumed = rowsOf(part);
  EXPECT_EQ(resumed[0].key, kept.key);
  EXPECT_EQ(resumed[0].timeMedian, kept.timeMedian);  // not rendered again
  std::vector<std::string> got, want;
  for (const ResultRow& r : resumed) got.push_back(withoutTiming(r));
  for (const ResultRow& r : rowsOf(s2)) want.push_back(withoutTiming(r));
  EXPECT_EQ(got, want);
  ASSERT_TRUE(mergeShards({s1, part, s3}, dir.file("m"), {}));
  // A shard directory resumed as another shard is refused.
  EXPECT_EQ(runShard(spec, part, 1, 3, cache).code(), ErrorCode::kBadInput);

  // Truth records that differ apart from timings are refused; timings alone may differ. (Every
  // row has one truth; at least two shards have rows: six configurations render.)
  std::vector<std::string> withRows;
  for (const std::string& d : {s1, s2, s3})
    if (!rowsOf(d).empty()) withRows.push_back(d);
  ASSERT_GE(withRows.size(), 2u);
  fs::path gtRecord;
  for (const auto& e : fs::directory_iterator(fs::path(withRows[0]) / "ground_truth"))
    if (e.path().filename().string().rfind("ft_", 0) != 0) gtRecord = e.path();
  ASSERT_FALSE(gtRecord.empty());
  const std::string original = test::readText(gtRecord.string());
  Json r = Json::parse(original);
  r["levels"][0]["seconds"] = 1234.5;
  test::writeText(gtRecord.string(), r.dump(2));
  EXPECT_TRUE(mergeShards({s1, s2, s3}, dir.file("m"), {}));
  r["final_dt"] = 0.123;
  test::writeText(gtRecord.string(), r.dump(2));
  refused({s1, s2, s3}, dir.file("m2"), "/final_dt");
  test::writeText(gtRecord.string(), original);
  // Rows of one truth that name different truth keys.
  std::vector<ResultRow> rows = rowsOf(withRows[1]);
  rows[0].gtKey = "0123456789abcdef";
  ASSERT_TRUE(writeResults(withRows[1] + "/results.csv", rows));
  refused({s1, s2, s3}, dir.file("m3"), "names gt_key 0123456789abcdef");
}

// SIGINT while the costs are estimated: no assignment is made from the scenes that did not load.
TEST(Shard, AnInterruptedEstimateWritesNoAssignment) {
  test::TempDir dir;
  const SweepSpec spec = loadSpec(writeSpec(dir));
  requestInterrupt(SIGINT);
  io::VolumeCache volumes;
  Expected<std::vector<std::uint64_t>> costs = estimateSweepCosts(spec, expandSweep(spec), &volumes);
  const Status run = runShard(spec, dir.file("s1"), 1, 3, dir.file("gt_cache"));
  clearInterrupt();
  ASSERT_FALSE(costs);
  EXPECT_EQ(costs.status().code(), ErrorCode::kInterrupted);
  EXPECT_EQ(run.code(), ErrorCode::kInterrupted);
  EXPECT_FALSE(fs::exists(dir.file("s1/shard.json")));
}

// The command line: bad --shard values are bad input naming --shard, and write nothing; a merge
// of an incomplete set is exit 2.
TEST(Shard, CliRefusesBadShardValues) {
  test::TempDir dir;
  const std::string spec = writeSpec(dir);
  for (const char* bad : {"0/3", "4/3", "x", "1/0"}) {
    const test::CliResult r = test::runCli("sweep " + spec + " -o " + dir.file("out") + " --shard " + bad);
    EXPECT_EQ(r.exitCode, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--shard"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir.file("out"))) << bad;
  }
  const test::CliResult one = test::runCli("sweep " + spec + " -o " + dir.file("s1") + " --shard 1/2 -q");
  ASSERT_EQ(one.exitCode, 0) << one.output;
  const test::CliResult merge = test::runCli("sweep merge " + dir.file("s1") + " -o " + dir.file("m"));
  EXPECT_EQ(merge.exitCode, 2) << merge.output;
  EXPECT_NE(merge.output.find("shards missing: 2/2"), std::string::npos) << merge.output;
}

/// Writes a lock file as another process would: {"host", "pid", "start"}, its mtime `age` s ago.
void writeLock(const std::string& path, const std::string& host, long long pid, double age) {
  test::writeText(path, Json{{"host", host}, {"pid", pid}, {"start", 0}}.dump() + "\n");
  const auto now = std::chrono::system_clock::now() - std::chrono::duration<double>(age);
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count();
  const struct timespec t[2] = {{time_t(ns / 1000000000), long(ns % 1000000000)}, {time_t(ns / 1000000000), long(ns % 1000000000)}};
  ASSERT_EQ(::utimensat(AT_FDCWD, path.c_str(), t, 0), 0);
}

// A lock whose owner's pid is dead on this host is taken over at once, whatever its age; so is a
// lock of another host not refreshed for longer than the timeout; a fresh one of another host is not.
TEST(CacheLock, AStaleLockIsTakenOver) {
  test::TempDir dir;
  const std::string lock = dir.file("gt_x.lock");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // a pid that no longer runs
  writeLock(lock, cacheLockHost(), child, 0.0);
  EXPECT_TRUE(cacheLockIsStale(lock, 3600.0));
  std::string notes;
  CacheLockOptions o;
  o.staleSeconds = 3600.0;
  o.note = [&](const std::string& n) { notes += n + "\n"; };
  const auto t0 = std::chrono::steady_clock::now();
  Expected<std::optional<CacheLock>> got = lockCacheEntry(lock, [] { return false; }, o);
  ASSERT_TRUE(got) << got.status().message();
  ASSERT_TRUE(got->has_value());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_NE(notes.find("taking over the stale lock"), std::string::npos) << notes;
  const std::optional<CacheLockOwner> owner = readCacheLock(lock);
  ASSERT_TRUE(owner);
  EXPECT_EQ(owner->pid, ::getpid());
  (*got)->release();
  EXPECT_FALSE(fs::exists(lock));

  writeLock(lock, "another-host.invalid", 1, 120.0);
  EXPECT_FALSE(cacheLockIsStale(lock, 600.0));
  EXPECT_TRUE(cacheLockIsStale(lock, 60.0));
  Expected<std::optional<CacheLock>> late = lockCacheEntry(lock, [] { return false; }, {});
  ASSERT_TRUE(late && late->has_value());
  late->reset();
  EXPECT_FALSE(fs::exists(lock));
}

// A live owner's lock makes the waiter wait until the entry appears (then it reads, holding
// nothing); the owner's heartbeat keeps its lock fresh; releasing removes only its own file.
TEST(CacheLock, ALiveLockIsWaitedFor) {
  test::TempDir dir;
  const std::string lock = dir.file("gt_y.lock"), entry = dir.file("gt_y.exr");
  writeLock(lock, cacheLockHost(), ::getpid(), 0.0);  // this process: alive
  std::thread owner([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    test::writeText(entry, "done");
    ::unlink(lock.c_str());
  });
  CacheLockOptions o;
  o.pollSeconds = 0.05;
  std::string notes;
  o.note = [&](const std::string& n) { notes += n + "\n"; };
  const auto t0 = std::chrono::steady_clock::now();
  Expected<std::optional<CacheLock>> got = lockCacheEntry(lock, [&] { return fs::exists(entry); }, o);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  owner.join();
  ASSERT_TRUE(got) << got.status().message();
  EXPECT_FALSE(got->has_value());  // the entry is ready: nothing to compute
  EXPECT_GE(waited, 0.7);
  EXPECT_NE(notes.find("waiting for " + lock), std::string::npos) << notes;

  // The heartbeat refreshes an old mtime; a successor's lock is not removed by the old owner.
  CacheLockOptions fast;
  fast.heartbeatSeconds = 0.05;
  Expected<std::optional<CacheLock>> mine = lockCacheEntry(dir.file("gt_z.lock"), [] { return false; }, fast);
  ASSERT_TRUE(mine && mine->has_value());
  const struct timespec old[2] = {{1000, 0}, {1000, 0}};
  ASSERT_EQ(::utimensat(AT_FDCWD, dir.file("gt_z.lock").c_str(), old, 0), 0);
  EXPECT_TRUE(cacheLockIsStale(dir.file("gt_z.lock"), 60.0));
  // Refreshed within a few heartbeats (up to 5 s on a loaded machine).
  for (int i = 0; i < 100 && cacheLockIsStale(dir.file("gt_z.lock"), 60.0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(cacheLockIsStale(dir.file("gt_z.lock"), 60.0));
  ::unlink(dir.file("gt_z.lock").c_str());
  writeLock(dir.file("gt_z.lock"), "successor", 2, 0.0);
  (*mine)->release();
  EXPECT_TRUE(fs::exists(dir.file("gt_z.lock")));
}

// Two processes' worth of ground-truth requests on one cache folder at once: one renders, the
// other reads what it wrote.
TEST(CacheLock, ConcurrentTruthsAreComputedOnce) {
  test::TempDir dir;
  test::writeText(dir.file("scene.json"), kScene);
  GroundTruthOptions g;
  g.bound = 1e-5;
  g.cacheDir = dir.file("cache");
  Expected<GroundTruth> a = Status::failure("not run"), b = Status::failure("not run");
  std::thread t([&] {
    io::VolumeCache v;
    a = groundTruth(dir.file("scene.json"), Json::object(), 1.0, g, 1, &v);
  });
  {
    io::VolumeCache v;
    b = groundTruth(dir.file("scene.json"), Json::object(), 1.0, g, 1, &v);
  }
  t.join();
  ASSERT_TRUE(a) << a.status().message();
  ASSERT_TRUE(b) << b.status().message();
  EXPECT_EQ(a->key, b->key);
  EXPECT_EQ(int(a->cached) + int(b->cached), 1);
  EXPECT_EQ(test::filmBitDifferences(a->image, b->image), 0);
  EXPECT_FALSE(fs::exists(dir.file("cache/gt_" + a->key + ".lock")));
}

// `mpirun -n 3 peakcast sweep SPEC -o DIR`: three ranks' shards under DIR/shards, merged by rank 0
// into DIR with the one-process sweep's rows.
TEST(ShardMpi, MpirunSweepEqualsTheOneProcessSweep) {
  if (!dist::built()) GTEST_SKIP() << "peakcast was built without MPI: install openmpi-bin and libopenmpi-dev "
                                      "(scripts/install-deps.sh) and reconfigure";
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "no mpirun on the PATH: install openmpi-bin";
  test::TempDir dir;
  const std::string specPath = writeSpec(dir);
  const SweepSpec spec = loadSpec(specPath);
  ASSERT_TRUE(runSweep(spec, dir.file("one"), SweepRunOptions{}));
  const std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout 300 mpirun -n 3 "
                          "--oversubscribe " + std::string(PEAKCAST_BIN) + " sweep " + specPath + " -o " +
                          dir.file("mpi") + " 2>&1";
  std::string output;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) output.append(buf, n);
  const int status = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  EXPECT_NE(output.find("[rank 3/3]"), std::string::npos) << output;
  EXPECT_NE(output.find("merged 3 shards"), std::string::npos) << output;
  for (int r = 1; r <= 3; ++r)
    EXPECT_TRUE(fs::exists(dir.file("mpi/shards/" + std::to_string(r) + "-of-3/shard.json"))) << r;
  const std::vector<ResultRow> one = rowsOf(dir.file("one")), mpi = rowsOf(dir.file("mpi"));
  ASSERT_EQ(mpi.size(), one.size());
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(withoutTiming(mpi[i]), withoutTiming(one[i])) << i;
  EXPECT_TRUE(fs::exists(dir.file("mpi/report.md")));
  EXPECT_TRUE(fs::exists(dir.file("mpi/gt_cache")));
}

}  // namespace
}  // namespace peakcast::eval
