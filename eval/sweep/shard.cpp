#include "eval/sweep/shard.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <queue>
#include <set>
#include <sstream>

#include "core/interrupt.h"
#include "core/paths.h"
#include "eval/sweep/results_table.h"
#include "io/atomic_file.h"
#include "render/work_estimate.h"

namespace peakcast::eval {

namespace fs = std::filesystem;
using io::Json;

namespace {

/// `s` as one shell word (single-quoted when it holds anything but [A-Za-z0-9_./:=@%+-]).
std::string shellWord(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./:=@%+-") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string shardName(int index, int count) { return std::to_string(index) + "/" + std::to_string(count); }

/// A JSON file, or std::nullopt with `error` set (missing or unreadable).
std::optional<Json> readJson(const fs::path& p, std::string* error) {
  if (!isRegularFile(p)) {
    *error = p.string() + ": missing";
    return std::nullopt;
  }
  try {
    return io::parseJsonFile(p.string());
  } catch (const InputError& e) {
    *error = e.message;
    return std::nullopt;
  }
}

/// The first JSON pointer at which `a` and `b` differ ("" when equal).
std::string firstDifference(const Json& a, const Json& b) {
  const Json patch = Json::diff(a, b);
  if (patch.empty()) return "";
  const std::string path = patch[0].value("path", std::string());
  return path.empty() ? "/" : path;
}

/// Regular files directly in `dir` (none when it does not exist), by name.
std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!isDirectory(dir)) return out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

/// `p` made absolute and normal, symbolic links resolved where it exists.
fs::path normalPath(const std::string& p) {
  std::error_code ec;
  fs::path w = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p).lexically_normal() : w;
}

bool inside(const fs::path& p, const fs::path& dir) {
  const fs::path rel = p.lexically_relative(dir);
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

Expected<SweepShard> parseShard(const std::string& text) {
  const auto bad = [&] {
    return Status::badInput("--shard " + text + ": must be I/N, whole numbers with 1 <= I <= N <= " +
                            std::to_string(kMaxShards) + " (e.g. --shard 2/3: the second of three shards)");
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) return bad();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  const auto digits = [](const std::string& s) {
    return s.size() <= 6 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(a) || !digits(b)) return bad();
  SweepShard s;
  s.index = std::stoi(a);
  s.count = std::stoi(b);
  if (s.count < 1 || s.count > kMaxShards || s.index < 1 || s.index > s.count) return bad();
  return s;
}

Expected<std::vector<std::uint64_t>> estimateSweepCosts(const SweepSpec& spec, const std::vector<SweepConfig>& configs,
                                                        io::VolumeCache* volumes) {
  std::vector<std::uint64_t> cost;
  cost.reserve(configs.size());
  const std::uint64_t renders = std::uint64_t(1 + spec.warmup + spec.repeats);
  // The estimate reads the camera, box, mode, Δt, Δs and W, never the lane, the peak opacity rule
  // or the backend: configurations that differ only there share one (loading a scene hashes its
  // channel data, the larger part of the time).
  std::map<std::string, std::uint64_t> memo;
  for (const SweepConfig& c : configs) {
    Json patch = sweepRenderPatch(spec, c);
    Json shape = patch;
    shape["render"].erase("precision");
    shape["render"].erase("peak_opacity");
    shape["render"].erase("threads");
    const std::string id = c.scene + "|" + shape.dump();
    if (const auto it = memo.find(id); it != memo.end()) {
      cost.push_back(it->second);
      continue;
    }
    Expected<io::LoadedScene> loaded = io::loadScene(c.scene, patch, volumes);
    // An interrupt is not a scene that does not load: no assignment is made from it.
    if (interruptRequested() || (!loaded && loaded.status().code() == ErrorCode::kInterrupted))
      return interruptedStatus("no shard.json was written");
    std::uint64_t k = 1;  // a scene that does not load: refused when its row runs
    if (loaded) {
      const WorkEstimate e = estimateWork(loaded->scene);
      const double work = std::isfinite(e.work()) && e.work() > 0.0 ? std::min(e.work(), 1e15) : 0.0;
      k = std::max<std::uint64_t>(1, std::uint64_t(std::llround(work)) * renders + e.rays);
    }
    memo[id] = k;
    cost.push_back(k);
  }
  return cost;
}

ShardAssignment assignShards(const std::vector<std::string>& keys, const std::vector<std::uint64_t>& cost, int count) {
  std::vector<std::size_t> order(keys.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return cost[a] != cost[b] ? cost[a] > cost[b] : keys[a] < keys[b];
  });
  ShardAssignment out;
  out.shardOf.assign(keys.size(), 0);
  out.load.assign(std::size_t(std::max(count, 1)), 0);
  // The least-loaded shard on top; equal loads: the lowest index.
  using Slot = std::pair<std::uint64_t, int>;
  std::priority_queue<Slot, std::vector<Slot>, std::greater<Slot>> heap;
  for (int s = 0; s < std::max(count, 1); ++s) heap.push({0, s});
  for (std::size_t i : order) {
    const Slot top = heap.top();
    heap.pop();
    out.shardOf[i] = top.second;
    out.load[std::size_t(top.second)] = top.first + cost[i];
    heap.push({top.first + cost[i], top.second});
  }
  return out;
}

std::string specHash(const SweepSpec& spec) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : spec.document.dump()) h = (h ^ c) * 1099511628211ull;
  std::ostringstream s;
  s << std::hex << h;
  return s.str();
}

Expected<std::vector<SweepConfig>> prepareShard(const SweepSpec& spec, const std::vector<SweepConfig>& configs,
                                                const std::string& outDir, const SweepRunOptions& options,
                                                const std::string& gtCache, io::VolumeCache* volumes) {
  const SweepShard sh = *options.shard;
  if (sh.count < 1 || sh.count > kMaxShards || sh.index < 1 || sh.index > sh.count)
    return Status::badInput("--shard " + shardName(sh.index, sh.count) + ": must be I/N with 1 <= I <= N <= " +
                            std::to_string(kMaxShards));
  const fs::path shardPath = fs::path(outDir) / "shard.json";
  const std::string hash = specHash(spec);
  std::map<std::string, std::size_t> byKey;
  for (std::size_t i = 0; i < configs.size(); ++i) byKey[configs[i].key()] = i;

  if (pathExists(shardPath)) {
    // A resumed shard keeps the keys it was given (a later peakcast may estimate otherwise).
    std::string error;
    const std::optional<Json> j = readJson(shardPath, &error);
    if (!j || !j->is_object()) return Status::badInput(shardPath.string() + ": not a shard record (" + error + ")");
    const int index = j->value("index", 0), count = j->value("count", 0);
    const std::string theirs = j->value("spec_hash", std::string());
    if (index != sh.index || count != sh.count || theirs != hash)
      return Status::badInput("-o " + outDir + ": holds shard " + shardName(index, count) + " of a spec with hash " +
                              theirs + "; this is shard " + shardName(sh.index, sh.count) + " of " + spec.path +
                              " (hash " + hash + "): use another directory");
    std::vector<SweepConfig> mine;
    std::set<std::size_t> picked;
    try {
      for (const Json& k : j->at("keys")) {
        const auto it = byKey.find(k.get<std::string>());
        if (it == byKey.end())
          return Status::badInput(shardPath.string() + ": keys: '" + k.get<std::string>() +
                                  "' is not a configuration of " + spec.path);
        picked.insert(it->second);
      }
    } catch (const std::exception&) {
      return Status::badInput(shardPath.string() + ": keys: must be a list of row keys");
    }
    for (std::size_t i : picked) mine.push_back(configs[i]);
    return mine;
  }
  if (pathExists(fs::path(outDir) / "results.csv"))
    return Status::badInput("-o " + outDir + ": holds a sweep's results.csv but no shard.json; a shard needs a "
                            "directory of its own");

  std::vector<std::string> keys;
  for (const SweepConfig& c : configs) keys.push_back(c.key());
  if (options.progress) {
    SweepProgress p;
    p.total = configs.size();
    p.what = "shard " + shardName(sh.index, sh.count) + ": estimating the cost of " + std::to_string(configs.size()) +
             " configurations (every shard computes the same assignment)";
    options.progress(p);
  }
  const Expected<std::vector<std::uint64_t>> costs = estimateSweepCosts(spec, configs, volumes);
  if (!costs) return costs.status();
  const std::vector<std::uint64_t>& cost = *costs;
  const ShardAssignment a = assignShards(keys, cost, sh.count);
  std::vector<SweepConfig> mine;
  Json mineKeys = Json::array(), mineCosts = Json::array();
  for (std::size_t i = 0; i < configs.size(); ++i)
    if (a.shardOf[i] == sh.index - 1) {
      mine.push_back(configs[i]);
      mineKeys.push_back(keys[i]);
      mineCosts.push_back(cost[i]);
    }
  const std::string specPath = fs::absolute(spec.path).lexically_normal().string();
  std::string resume = options.resumeCommand;
  if (resume.empty())
    resume = "peakcast sweep " + shellWord(specPath) + " -o " + shellWord(fs::absolute(outDir).lexically_normal().string()) +
             " --shard " + shardName(sh.index, sh.count) +
             (options.gtCache.empty() ? "" : " --gt-cache " + shellWord(fs::absolute(options.gtCache).lexically_normal().string()));
  const Json record{{"peakcast_shard", 1},
                    {"index", sh.index},
                    {"count", sh.count},
                    {"spec_path", specPath},
                    {"spec_hash", hash},
                    {"gt_cache", fs::absolute(gtCache).lexically_normal().string()},
                    {"resume", resume},
                    {"configurations", configs.size()},
                    {"cost_model", "estimated TF samples (render/work_estimate.h) x (1 + warmup + repeats) + pixels; "
                                   "greedy, largest first (ties by key), to the least-loaded shard (ties: lowest index)"},
                    {"cost", a.load[std::size_t(sh.index - 1)]},
                    {"cost_per_shard", a.load},
                    {"keys", mineKeys},
                    {"costs", mineCosts}};
  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (Status s = io::writeFileAtomic(shardPath.string(), record.dump(2) + "\n"); !s) return s;
  return mine;
}

Json withoutTimings(const Json& record) {
  if (record.is_object()) {
    Json out = Json::object();
    for (const auto& [k, v] : record.items())
      if (k != "seconds") out[k] = withoutTimings(v);
    return out;
  }
  if (record.is_array()) {
    Json out = Json::array();
    for (const Json& v : record) out.push_back(withoutTimings(v));
    return out;
  }
  return record;
}

Expected<MergeSummary> mergeShards(const std::vector<std::string>& dirs, const std::string& outDir,
                                   const SweepRunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (dirs.empty()) return Status::badInput("sweep merge: name the shard directories (DIR1 DIR2 ...)");
  struct Shard {
    std::string dir;
    Json record, spec;
    int index = 0, count = 0;
    std::vector<std::string> keys;
    std::vector<ResultRow> rows;
    Json notApplicable = Json::array();
  };
  std::vector<Shard> shards;
  for (const std::string& d : dirs) {
    Shard s;
    s.dir = d;
    std::string error;
    if (!isDirectory(d)) return Status::badInput(d + ": not a directory (a shard's -o DIR)");
    const std::optional<Json> rec = readJson(fs::path(d) / "shard.json", &error);
    if (!rec || !rec->is_object())
      return Status::badInput(d + ": not a shard's output (" + error + "; run `peakcast sweep SPEC -o " + d +
                              " --shard I/N` first)");
    s.record = *rec;
    const std::optional<Json> spec = readJson(fs::path(d) / "spec.json", &error);
    if (!spec) return Status::badInput(d + ": " + error);
    s.spec = *spec;
    try {
      s.index = s.record.at("index").get<int>();
      s.count = s.record.at("count").get<int>();
      for (const Json& k : s.record.at("keys")) s.keys.push_back(k.get<std::string>());
      s.record.at("spec_path").get<std::string>();
    } catch (const std::exception&) {
      return Status::badInput(d + "/shard.json: index, count, keys and spec_path are required");
    }
    shards.push_back(std::move(s));
  }
  // One spec, one N.
  const Shard& first = shards.front();
  for (const Shard& s : shards) {
    if (s.spec != first.spec)
      return Status::badInput(s.dir + "/spec.json: not the spec of " + first.dir + "/spec.json (they differ at " +
                              firstDifference(first.spec, s.spec) + "); merge shards of one sweep");
    if (s.count != first.count)
      return Status::badInput(s.dir + ": shard " + shardName(s.index, s.count) + ", but " + first.dir + " is shard " +
                              shardName(first.index, first.count) + ": the shards were cut for different N");
  }
  const int count = first.count;
  // Shards 1..N, each once.
  std::map<int, std::string> byIndex;
  for (const Shard& s : shards) {
    if (s.index < 1 || s.index > count)
      return Status::badInput(s.dir + "/shard.json: index " + std::to_string(s.index) + " is not in [1, " +
                              std::to_string(count) + "]");
    if (byIndex.count(s.index))
      return Status::badInput("shard " + shardName(s.index, count) + " is given twice: " + byIndex[s.index] + " and " +
                              s.dir);
    byIndex[s.index] = s.dir;
  }
  if (int(byIndex.size()) != count) {
    std::string missing;
    for (int i = 1; i <= count; ++i)
      if (!byIndex.count(i)) missing += (missing.empty() ? "" : ", ") + shardName(i, count);
    return Status::badInput("shards missing: " + missing + " (given " + std::to_string(byIndex.size()) + " of " +
                            std::to_string(count) + "); name every shard's directory");
  }
  // The spec itself (its scenes are relative to it): the file the shards ran, unchanged.
  Expected<SweepSpec> spec = Status::badInput("");
  std::string specErrors;
  for (const Shard& s : shards) {
    const std::string path = s.record.at("spec_path").get<std::string>();
    Expected<SweepSpec> candidate = loadSweepSpec(path);
    if (!candidate) {
      specErrors += (specErrors.empty() ? "" : "; ") + candidate.status().message();
      continue;
    }
    if (candidate->document != first.spec) {
      specErrors += (specErrors.empty() ? "" : "; ") + path + ": changed since the shards ran (differs from " +
                    s.dir + "/spec.json at " + firstDifference(first.spec, candidate->document) + ")";
      continue;
    }
    spec = std::move(candidate);
    break;
  }
  if (!spec)
    return Status::badInput("sweep merge: the spec the shards ran (shard.json spec_path) is needed as it was: " +
                            specErrors);
  const std::vector<SweepConfig> configs = expandSweep(*spec);
  std::map<std::string, std::size_t> position;
  for (std::size_t i = 0; i < configs.size(); ++i) position[configs[i].key()] = i;
  // The shards' keys partition the expansion.
  std::map<std::string, const Shard*> owner;
  for (const Shard& s : shards)
    for (const std::string& k : s.keys) {
      if (!position.count(k))
        return Status::badInput(s.dir + "/shard.json: key '" + k + "' is not a configuration of " + spec->path);
      if (const auto it = owner.find(k); it != owner.end())
        return Status::badInput(s.dir + ": configuration '" + k + "' is also assigned to " + it->second->dir +
                                " (shards cut by different peakcast versions?); rerun one of them in a new directory");
      owner[k] = &s;
    }
  if (owner.size() != configs.size()) {
    for (const SweepConfig& c : configs)
      if (!owner.count(c.key()))
        return Status::badInput("sweep merge: configuration '" + c.key() + "' is in no shard's keys (" +
                                std::to_string(configs.size() - owner.size()) +
                                " in all; shards cut by different peakcast versions?)");
  }
  // Every shard finished, with rows only of its own configurations.
  for (Shard& s : shards) {
    const std::string csv = (fs::path(s.dir) / "results.csv").string();
    if (pathExists(csv)) {
      Expected<std::vector<ResultRow>> rows = readResults(csv);
      if (!rows) return Status::badInput(s.dir + ": " + rows.status().message());
      s.rows = std::move(*rows);
    }
    std::string error;
    if (const std::optional<Json> na = readJson(fs::path(s.dir) / "not_applicable.json", &error); na && na->is_array())
      s.notApplicable = *na;
    const std::set<std::string> mine(s.keys.begin(), s.keys.end());
    std::set<std::string> done;
    for (const ResultRow& r : s.rows) {
      if (!mine.count(r.key))
        return Status::badInput(csv + ": row '" + r.key + "' is not one of shard " + shardName(s.index, count) +
                                "'s configurations (shard.json keys)");
      done.insert(r.key);
    }
    for (const Json& e : s.notApplicable) done.insert(e.value("key", std::string()));
    std::size_t missing = 0;
    std::string firstMissing;
    for (const std::string& k : s.keys)
      if (!done.count(k) && missing++ == 0) firstMissing = k;
    if (missing)
      return Status::badInput(s.dir + ": shard " + shardName(s.index, count) + " is unfinished: " +
                              std::to_string(missing) + " of its " + std::to_string(s.keys.size()) +
                              " rows are missing (first: " + firstMissing + "); resume it with: " +
                              s.record.value("resume", std::string("peakcast sweep SPEC -o " + s.dir + " --shard " +
                                                                   shardName(s.index, count))));
  }
  // One truth, one key: rows of one scene and truth patch name the same gt_key and ft_key.
  struct TruthKeys {
    std::string gt, ft, dir, row;
  };
  std::map<std::string, TruthKeys> truthKeys;
  for (const Shard& s : shards)
    for (const ResultRow& r : s.rows) {
      const std::string id = sweepTruthId(*spec, configs[position.at(r.key)]);
      const auto [it, fresh] = truthKeys.insert({id, {r.gtKey, r.ftKey, s.dir, r.key}});
      if (!fresh && (it->second.gt != r.gtKey || it->second.ft != r.ftKey))
        return Status::badInput(s.dir + "/results.csv: row '" + r.key + "' names gt_key " + r.gtKey + ", ft_key " +
                                r.ftKey + "; " + it->second.dir + "'s row '" + it->second.row + "' of the same truth names " +
                                it->second.gt + ", " + it->second.ft + " (shards run by different peakcast versions?)");
    }
  // Records of one truth agree apart from their timings.
  std::map<std::string, std::pair<Json, std::string>> records;
  for (const Shard& s : shards)
    for (const fs::path& f : filesIn(fs::path(s.dir) / "ground_truth")) {
      if (f.extension() != ".json") continue;
      std::string error;
      const std::optional<Json> j = readJson(f, &error);
      if (!j) return Status::badInput(error);
      const Json plain = withoutTimings(*j);
      const auto [it, fresh] = records.insert({f.filename().string(), {plain, s.dir}});
      if (!fresh && it->second.first != plain)
        return Status::badInput(f.string() + ": differs from " + it->second.second + "/ground_truth/" +
                                f.filename().string() + " at " + firstDifference(it->second.first, plain) +
                                " (apart from timings the records of one truth must be equal)");
    }
  // Where the merge goes: never into a shard, nor over a sweep of its own.
  const fs::path out = normalPath(outDir);
  for (const Shard& s : shards) {
    const fs::path d = normalPath(s.dir);
    if (out == d || inside(out, d))
      return Status::badInput("-o " + outDir + ": is shard " + shardName(s.index, count) + "'s directory " + s.dir +
                              " or inside it; merge into a new directory or the shards' parent");
  }
  if (pathExists(out / "shard.json"))
    return Status::badInput("-o " + outDir + ": holds a shard (shard.json); merge into a new directory or the shards' parent");
  if (pathExists(out / "results.csv") && !pathExists(out / "merged.json"))
    return Status::badInput("-o " + outDir + ": holds a sweep of its own (results.csv, no merged.json); merge into "
                            "another directory");
  for (fs::path q = out; !q.empty(); q = q.parent_path()) {
    if (pathExists(q) && !isDirectory(q)) return Status::badInput("-o " + outDir + ": " + q.string() + " is a file");
    if (q == q.parent_path()) break;
  }

  std::error_code ec;
  fs::create_directories(out / "images", ec);
  fs::create_directories(out / "ground_truth", ec);
  if (!isDirectory(out / "images") || !isDirectory(out / "ground_truth"))
    return Status::failure(outDir + ": cannot create the output directory");
  MergeSummary summary;
  summary.shards = count;
  std::vector<const Shard*> ordered;
  for (const auto& [i, d] : byIndex)
    for (const Shard& s : shards)
      if (s.index == i) ordered.push_back(&s);
  Json shardList = Json::array();
  for (const Shard* s : ordered)
    shardList.push_back({{"index", s->index},
                         {"dir", normalPath(s->dir).string()},
                         {"rows", s->rows.size()},
                         {"cost", s->record.value("cost", std::uint64_t(0))}});
  if (Status s = io::writeFileAtomic((out / "merged.json").string(),
                                     Json{{"peakcast_merge", 1}, {"count", count}, {"spec_hash", specHash(*spec)},
                                          {"shards", shardList}}.dump(2) + "\n");
      !s)
    return s;
  // Images and truth records (a truth's preview and record may be in several shards: equal).
  std::set<std::string> copied;
  for (const Shard* s : ordered)
    for (const char* sub : {"images", "ground_truth"})
      for (const fs::path& f : filesIn(fs::path(s->dir) / sub)) {
        const fs::path to = out / sub / f.filename();
        if (!copied.insert(to.string()).second) continue;
        if (fs::equivalent(f, to, ec)) continue;
        fs::copy_file(f, to, fs::copy_options::overwrite_existing, ec);
        if (ec) return Status::failure(to.string() + ": cannot copy " + f.string() + ": " + ec.message());
        ++(std::string(sub) == "images" ? summary.images : summary.records);
      }
  // The rows and the not-applicable list in the one-process expansion order.
  std::vector<const ResultRow*> rowAt(configs.size(), nullptr);
  for (const Shard* s : ordered)
    for (const ResultRow& r : s->rows) rowAt[position.at(r.key)] = &r;
  std::vector<ResultRow> rows;
  for (const ResultRow* r : rowAt)
    if (r) rows.push_back(*r);
  std::vector<std::pair<std::size_t, Json>> na;
  for (const Shard* s : ordered)
    for (const Json& e : s->notApplicable)
      if (const auto it = position.find(e.value("key", std::string())); it != position.end()) na.push_back({it->second, e});
  std::stable_sort(na.begin(), na.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  Json notApplicable = Json::array();
  for (const auto& [i, e] : na) notApplicable.push_back(e);
  summary.rows = rows.size();
  summary.notApplicable = notApplicable.size();
  if (Status s = writeResults((out / "results.csv").string(), rows); !s) return s;
  if (Status s = io::writeFileAtomic((out / "spec.json").string(), spec->document.dump(2) + "\n"); !s) return s;
  SweepProgress progress;
  progress.total = progress.done = configs.size();
  if (Status s = finishSweep(*spec, out.string(), notApplicable, options, progress); !s) return s;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace peakcast::eval
