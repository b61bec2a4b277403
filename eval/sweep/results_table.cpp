#include "eval/sweep/results_table.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/paths.h"
#include "io/atomic_file.h"

namespace peakcast::eval {

namespace fs = std::filesystem;

namespace {

std::string num(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (std::isnan(x)) return "nan";
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

/// Fields never hold commas or quotes except the key and names; quote those that do.
std::string field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}


double toDouble(const std::string& s) {
  if (s == "inf") return HUGE_VAL;
  if (s == "-inf") return -HUGE_VAL;
  if (s == "nan") return std::nan("");
  std::size_t used = 0;
  const double v = std::stod(s, &used);
  if (used != s.size()) throw std::invalid_argument(s);
  return v;
}

std::string header() {
  std::string h;
  for (const std::string& c : resultColumns()) h += (h.empty() ? "" : ",") + c;
  return h;
}

}  // namespace

const std::vector<std::string>& resultColumns() {
  static const std::vector<std::string> kColumns{
      "key",         "sweep",       "scene",        "scene_hash",     "mode",          "precision",
      "dt",          "ds",          "tf_res",       "peak_opacity",   "width",         "height",
      "threads",     "repeats",     "time_median_s", "time_min_s",    "time_max_s",    "table_s",
      "samples",     "segments",    "samples_per_segment", "samples_per_s", "cap_hits", "solver_iterations",
      "rmse",        "psnr",        "max_abs",      "ssim",           "frac_above",    "threshold",
      "feature_recall", "gt_key",   "gt_dt",        "gt_converged",   "gt_last_diff",  "backend",
      "feat_recall", "feat_precision", "feat_f1", "hole_rate", "false_rate", "late_rate",
      "depth_err_mean_vox", "depth_err_max_vox", "tau_z", "ft_key", "ft_self_check_changed", "flip_gt", "flip_feat"};
  return kColumns;
}

std::string formatRow(const ResultRow& r) {
  std::ostringstream s;
  s << field(r.key) << ',' << field(r.sweep) << ',' << field(r.scene) << ',' << r.sceneHash << ',' << r.mode << ','
    << r.precision << ',' << num(r.dt) << ',' << (r.ds ? num(*r.ds) : "") << ','
    << (r.tfRes ? std::to_string(*r.tfRes) : "") << ',' << (r.peakOpacity ? *r.peakOpacity : "") << ',' << r.width
    << ',' << r.height << ',' << r.threads << ',' << r.repeats << ',' << num(r.timeMedian) << ',' << num(r.timeMin)
    << ',' << num(r.timeMax) << ',' << num(r.tableSeconds) << ',' << r.samples << ',' << r.segments << ','
    << num(r.segments ? double(r.samples) / double(r.segments) : 0.0) << ',' << num(r.samplesPerSecond) << ','
    << r.capHits << ',' << r.solverIterations << ',' << num(r.rmse) << ',' << num(r.psnr) << ',' << num(r.maxAbs)
    << ',' << num(r.ssim) << ',' << num(r.fracAbove) << ',' << num(r.threshold) << ',' << num(r.featureRecall)
    << ',' << r.gtKey << ',' << num(r.gtDt) << ',' << (r.gtConverged ? "true" : "false") << ','
    << num(r.gtLastDiff) << ',' << r.backend << ',' << num(r.featRecall) << ',' << num(r.featPrecision) << ','
    << num(r.featF1) << ',' << num(r.holeRate) << ',' << num(r.falseRate) << ',' << num(r.lateRate) << ','
    << num(r.depthErrMean) << ',' << num(r.depthErrMax) << ',' << num(r.tauZ) << ',' << r.ftKey << ','
    << r.ftSelfCheckChanged << ',' << num(r.flipGt) << ',' << num(r.flipFeat);
  return s.str();
}

std::optional<ResultRow> parseRow(const std::string& line) {
  const std::vector<std::string> f = splitCsv(line);
  if (f.size() != resultColumns().size()) return std::nullopt;
  try {
    ResultRow r;
    std::size_t i = 0;
    r.key = f[i++];
    r.sweep = f[i++];
    r.scene = f[i++];
    r.sceneHash = f[i++];
    r.mode = f[i++];
    r.precision = f[i++];
    r.dt = toDouble(f[i++]);
    if (!f[i].empty()) r.ds = toDouble(f[i]);
    ++i;
    if (!f[i].empty()) r.tfRes = std::stoi(f[i]);
    ++i;
    if (!f[i].empty()) r.peakOpacity = f[i];
    ++i;
    r.width = std::stoi(f[i++]);
    r.height = std::stoi(f[i++]);
    r.threads = std::stoi(f[i++]);
    r.repeats = std::stoi(f[i++]);
    r.timeMedian = toDouble(f[i++]);
    r.timeMin = toDouble(f[i++]);
    r.timeMax = toDouble(f[i++]);
    r.tableSeconds = toDouble(f[i++]);
    r.samples = std::stoull(f[i++]);
    r.segments = std::stoull(f[i++]);
    ++i;  // samples_per_segment is derived
    r.samplesPerSecond = toDouble(f[i++]);
    r.capHits = std::stoull(f[i++]);
    r.solverIterations = std::stoull(f[i++]);
    r.rmse = toDouble(f[i++]);
    r.psnr = toDouble(f[i++]);
    r.maxAbs = toDouble(f[i++]);
    r.ssim = toDouble(f[i++]);
    r.fracAbove = toDouble(f[i++]);
    r.threshold = toDouble(f[i++]);
    r.featureRecall = toDouble(f[i++]);
    r.gtKey = f[i++];
    r.gtDt = toDouble(f[i++]);
    if (f[i] != "true" && f[i] != "false") return std::nullopt;
    r.gtConverged = f[i++] == "true";
    r.gtLastDiff = toDouble(f[i++]);
    r.backend = f[i++];
    if (r.backend != "cpu" && r.backend != "gpu") return std::nullopt;
    // The feature and FLIP columns: empty in a row upgraded from an earlier table.
    auto opt = [&](double& v) {
      v = f[i].empty() ? kNaN : toDouble(f[i]);
      ++i;
    };
    opt(r.featRecall);
    opt(r.featPrecision);
    opt(r.featF1);
    opt(r.holeRate);
    opt(r.falseRate);
    opt(r.lateRate);
    opt(r.depthErrMean);
    opt(r.depthErrMax);
    opt(r.tauZ);
    r.ftKey = f[i++];
    r.ftSelfCheckChanged = f[i].empty() ? -1 : std::stoll(f[i]);
    ++i;
    opt(r.flipGt);
    opt(r.flipFeat);
    return r;
  } catch (...) {
    return std::nullopt;
  }
}

Status ResultsTable::open(const std::string& path, const std::function<void(const std::string&)>& warning) {
  path_ = path;
  keys_.clear();
  if (!pathExists(path)) return io::writeFileAtomic(path, header() + "\n");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::failure(path + ": cannot read the results table");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  // A row cut off by a kill has no final newline: drop it (its configuration reruns).
  bool repaired = false;
  if (!text.empty() && text.back() != '\n') {
    const std::size_t nl = text.rfind('\n');
    const std::size_t torn = nl == std::string::npos ? text.size() : text.size() - nl - 1;
    text = nl == std::string::npos ? std::string() : text.substr(0, nl + 1);
    repaired = true;
    if (warning)
      warning(path + ": dropped a partial last row (" + std::to_string(torn) +
              " bytes without a line end, cut off by a kill); its configuration runs again");
  }
  // A table from an earlier peakcast: its header is a prefix of this one's, ending at
  // `gt_last_diff` (every row rendered on the CPU) or at `backend`. Its rows get the missing
  // columns ("cpu", then empty feature and FLIP values: read as NaN, never recomputed).
  {
    const std::vector<std::string>& cols = resultColumns();
    const std::size_t firstLine = text.find('\n');
    const std::vector<std::string> have = splitCsv(text.substr(0, firstLine));
    const auto backendAt = std::find(cols.begin(), cols.end(), "backend") - cols.begin();
    if (firstLine != std::string::npos && have.size() < cols.size() && have.size() >= std::size_t(backendAt) &&
        std::equal(have.begin(), have.end(), cols.begin())) {
      std::istringstream old(text);
      std::string l, upgraded = header() + "\n";
      std::getline(old, l);
      std::size_t rowsUpgraded = 0;
      while (std::getline(old, l)) {
        if (have.size() == std::size_t(backendAt)) l += ",cpu";
        l += std::string(cols.size() - std::max(have.size(), std::size_t(backendAt) + 1), ',');
        upgraded += l + "\n";
        ++rowsUpgraded;
      }
      text = upgraded;
      repaired = true;
      if (warning && rowsUpgraded)
        warning(path + ": " + std::to_string(rowsUpgraded) + " rows from an earlier peakcast have no feature or FLIP "
                "metrics (their columns are left empty; delete those rows to recompute them)");
    }
  }
  std::istringstream lines(text);
  std::string line;
  if (!std::getline(lines, line) || line != header())
    return Status::badInput(path + ": line 1: not a peakcast results table of this version (expected the header '" +
                            header() + "'); use a new output directory");
  int lineNo = 1;
  while (std::getline(lines, line)) {
    ++lineNo;
    const std::optional<ResultRow> r = parseRow(line);
    if (!r) return Status::badInput(path + ": line " + std::to_string(lineNo) + ": not a results row");
    keys_.insert(r->key);
  }
  if (repaired) return io::writeFileAtomic(path, text.empty() ? header() + "\n" : text);
  return Status();
}

Status ResultsTable::append(const ResultRow& row) {
  const std::string line = formatRow(row) + "\n";
  const int fd = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) return Status::failure(path_ + ": cannot append: " + std::strerror(errno));
  const ssize_t n = ::write(fd, line.data(), line.size());  // one write: the row appears whole
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (n != ssize_t(line.size()) || !synced) return Status::failure(path_ + ": cannot append a row: " + std::strerror(errno));
  keys_.insert(row.key);
  return Status();
}

Expected<std::vector<ResultRow>> readResults(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::failure(path + ": cannot read the results table");
  std::string line;
  std::vector<ResultRow> rows;
  if (!std::getline(in, line) || line != header()) return Status::badInput(path + ": line 1: not a results table header");
  int lineNo = 1;
  while (std::getline(in, line)) {
    ++lineNo;
    const std::optional<ResultRow> r = parseRow(line);
    if (!r) return Status::badInput(path + ": line " + std::to_string(lineNo) + ": not a results row");
    rows.push_back(*r);
  }
  return rows;
}

Status writeResults(const std::string& path, const std::vector<ResultRow>& rows) {
  std::string text = header() + "\n";
  for (const ResultRow& r : rows) text += formatRow(r) + "\n";
  return io::writeFileAtomic(path, text);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace peakcast::eval
