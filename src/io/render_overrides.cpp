#include "io/render_overrides.h"

#include <cctype>
#include <cmath>
#include <sstream>
#include <utility>

#include "peakcast/modes.h"
#include "peakcast/render_options.h"
#include "peakcast/volume.h"
#include "volume/sampler_packet.h"

namespace peakcast::io {

namespace {

/// kBadInput naming `flag` unless `value` is one of E's names (its table, peakcast/enum_names.h);
/// `extra` lists names the option accepts besides them.
template <class E>
Status checkEnumName(const std::string& flag, const std::string& value, const std::string& extra = "") {
  if (parseEnumName<E>(value)) return Status::ok();
  std::string names = extra;
  for (const std::string& n : enumNameList<E>()) names += (names.size() > extra.size() ? ", " : "") + n;
  return Status::badInput(flag + ": '" + value + "' must be one of " + names);
}

}  // namespace

std::string overrideName(std::string_view key, OverrideSpelling spelling) {
  std::string name(key);
  if (spelling == OverrideSpelling::kKeyword) return name;
  for (char& c : name)
    if (c == '_') c = '-';
  return "--" + name;
}

Expected<Json> overridesToPatch(const RenderOverrides& o, OverrideSpelling spelling) {
  const auto flag = [spelling](std::string_view key) { return overrideName(key, spelling); };
  Json patch = Json::object();
  Json r = Json::object();
  if (o.mode) {
    if (!parseMode(*o.mode) && *o.mode != kIsosurfaceMeshName)
      return Status::badInput(flag("mode") + ": '" + *o.mode + "' is not an implemented mode (implemented: " +
                              renderModeNameList() + ")");
    r["mode"] = *o.mode;
  }
  if (o.dt) {
    if (!(std::isfinite(*o.dt) && *o.dt > 0.0)) return Status::badInput(flag("dt") + ": must be finite and > 0");
    r["dt"] = *o.dt;
  }
  if (o.ds) {
    if (!(std::isfinite(*o.ds) && *o.ds > 0.0)) return Status::badInput(flag("ds") + ": must be finite and > 0");
    r["ds"] = *o.ds;
  }
  if (o.tfRes) {
    if (*o.tfRes < 1) return Status::badInput(flag("tf_res") + ": must be ≥ 1");
    r["tf_res"] = *o.tfRes;
  }
  if (o.threads) {
    if (*o.threads < 0) return Status::badInput(flag("threads") + ": must be ≥ 0 (0 = all cores)");
    r["threads"] = *o.threads;
  }
  if (o.tile) {
    if (*o.tile < 1) return Status::badInput(flag("tile") + ": must be ≥ 1");
    r["tile"] = *o.tile;
  }
  if (o.precision) {
    if (Status st = checkEnumName<Precision>(flag("precision"), *o.precision); !st) return st;
    r["precision"] = *o.precision;
  }
  if (o.packetMath) {
    if (Status st = checkEnumName<PacketMath>(flag("packet_math"), *o.packetMath); !st) return st;
    r["packet_math"] = *o.packetMath;
  }
  if (o.channelLayout) {
    if (*o.channelLayout != "auto")
      if (Status st = checkEnumName<ChannelLayout>(flag("channel_layout"), *o.channelLayout, "auto, "); !st) return st;
    r["channel_layout"] = *o.channelLayout;
  }
  if (o.simd) {  // not a scene field: it picks how the packet lane runs, never a pixel
    if (Status st = setSimdTarget(*o.simd); !st) return Status::badInput(flag("simd") + ": " + st.message());
  }
  if (o.volumeBox) {
    if (Status st = checkEnumName<VolumeBox>(flag("volume_box"), *o.volumeBox); !st) return st;
    r["volume_box"] = *o.volumeBox;
  }
  if (o.size) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    std::istringstream s(*o.size);
    if (!(s >> w >> x >> h) || (x != 'x' && x != 'X') || (s >> extra) || w < 1 || h < 1)
      return Status::badInput(flag("size") + ": '" + *o.size + "' is not WxH with W, H ≥ 1 (e.g. 512x512)");
    patch["camera"]["size"] = {w, h};
  }
  if (!r.empty()) patch["render"] = r;
  return patch;
}

Status blameOverrides(const Status& s, const RenderOverrides& o, OverrideSpelling spelling) {
  if (s || s.code() != ErrorCode::kBadInput) return s;
  const std::pair<bool, std::pair<const char*, const char*>> fields[] = {
      {bool(o.mode), {"render.mode", "mode"}},
      {bool(o.precision), {"render.precision", "precision"}},
      {bool(o.size), {"camera.size", "size"}},
      {bool(o.volumeBox), {"render.volume_box", "volume_box"}},
      {bool(o.packetMath), {"render.packet_math", "packet_math"}},
      {bool(o.channelLayout), {"render.channel_layout", "channel_layout"}},
      {bool(o.dt), {"render.dt", "dt"}},
      {bool(o.ds), {"render.ds", "ds"}},
      {bool(o.tfRes), {"render.tf_res", "tf_res"}},
      {bool(o.threads), {"render.threads", "threads"}},
      {bool(o.tile), {"render.tile", "tile"}}};
  std::string msg = s.message();
  const auto wordChar = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (const auto& [set, names] : fields) {
    if (!set) continue;
    const std::string field = names.first;
    for (std::size_t at = msg.find(field); at != std::string::npos; at = msg.find(field, at + 1)) {
      const std::size_t end = at + field.size();
      if ((at > 0 && (wordChar(msg[at - 1]) || msg[at - 1] == '.')) || (end < msg.size() && wordChar(msg[end])))
        continue;
      msg.replace(at, field.size(), overrideName(names.second, spelling) + " (" + field + ")");
      break;
    }
  }
  return Status::badInput(msg);
}

}  // namespace peakcast::io
