// peakcast — VTK's messages captured instead of printed, for the lifetime of one read
// (shared by the VTK-backed readers: vtk_reader.cpp, nifti_convert.cpp, vtu_resample.cpp).
//
// VTK does not throw: it reports problems through its global output window and vtkLogger
// (stderr), sometimes only as warnings. A ScopedCapture collects them so that a reader can
// turn them into a Status that quotes VTK. Reads that use one are serialised (VTK's output
// window, warning switch and logger are global).
#pragma once

#include <algorithm>
#include <cctype>
#include <mutex>
#include <string>
#include <vector>

#include <vtkLogger.h>
#include <vtkObject.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

namespace peakcast::io::vtkcapture {

/// An output window that keeps VTK's messages instead of printing them.
class CaptureOutputWindow : public vtkOutputWindow {
 public:
  static CaptureOutputWindow* New();
  vtkTypeMacro(CaptureOutputWindow, vtkOutputWindow);

  void DisplayText(const char* text) override { append(warnings, text); }
  void DisplayErrorText(const char* text) override { append(errors, text); }
  void DisplayWarningText(const char* text) override { append(warnings, text); }
  void DisplayGenericWarningText(const char* text) override { append(warnings, text); }
  void DisplayDebugText(const char*) override {}

  std::vector<std::string> errors;
  std::vector<std::string> warnings;

 private:
  static void append(std::vector<std::string>& to, const char* text) {
    if (text != nullptr && to.size() < 64) to.emplace_back(text);
  }
};

/// VTK's output window, warning switch and logger are global: reads are serialised.
std::mutex& vtkReadMutex();

inline std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// For the lifetime of one read: VTK's messages go to a CaptureOutputWindow, and nothing to
/// stderr. (VTK 9.1 sends every vtkErrorMacro/vtkWarningMacro both to the output window and
/// to vtkLogger, i.e. loguru, which prints to stderr; the loguru stderr sink is switched off
/// meanwhile. vtkLogger has no getter for the stderr level: it is restored to the current
/// verbosity cutoff, which is the stderr level unless someone added a more verbose sink.)
class ScopedCapture {
 public:
  ScopedCapture() : lock_(vtkReadMutex()) {
    previous_ = vtkOutputWindow::GetInstance();
    if (previous_ != nullptr) previous_->Register(nullptr);
    capture_ = vtkSmartPointer<CaptureOutputWindow>::New();
    vtkOutputWindow::SetInstance(capture_);
    previousWarningDisplay_ = vtkObject::GetGlobalWarningDisplay();
    vtkObject::GlobalWarningDisplayOn();  // messages must reach the capture window
    previousStderr_ = vtkLogger::GetCurrentVerbosityCutoff();
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  }
  ~ScopedCapture() {
    vtkLogger::SetStderrVerbosity(previousStderr_);
    vtkObject::SetGlobalWarningDisplay(previousWarningDisplay_);
    vtkOutputWindow::SetInstance(previous_);
    if (previous_ != nullptr) previous_->UnRegister(nullptr);
  }
  ScopedCapture(const ScopedCapture&) = delete;
  ScopedCapture& operator=(const ScopedCapture&) = delete;

  /// True when VTK reported an error, or a warning that says a read went wrong (the legacy
  /// reader's "Error reading binary data!" and vtkImageReader's "File operation failed" for
  /// short files are only warnings, and the reader returns a half-filled image).
  bool failed() const {
    if (!capture_->errors.empty()) return true;
    for (const auto& w : capture_->warnings) {
      const std::string text = lower(body(w));
      if (text.find("error") != std::string::npos || text.find("fail") != std::string::npos) {
        return true;
      }
    }
    return false;
  }

  /// What VTK said: up to two distinct messages, each on one line. The executive's generic
  /// "Algorithm ... returned failure for request" is used only when nothing else was said.
  std::string said() const {
    std::vector<std::string> picked;
    auto take = [&](const std::vector<std::string>& from, bool onlyFailures) {
      for (const auto& m : from) {
        std::string t = tidy(m);
        if (t.empty() || t.rfind("Algorithm ", 0) == 0) continue;
        if (onlyFailures) {
          const std::string l = lower(t);
          if (l.find("error") == std::string::npos && l.find("fail") == std::string::npos) continue;
        }
        if (std::find(picked.begin(), picked.end(), t) == picked.end()) picked.push_back(t);
        if (picked.size() == 2) return;
      }
    };
    take(capture_->errors, false);
    if (picked.size() < 2) take(capture_->warnings, true);
    if (picked.empty()) take(capture_->warnings, false);  // e.g. NRRD "Unknown type: 'x'"
    if (picked.empty() && !capture_->errors.empty()) {
      std::string t = tidy(capture_->errors[0]);
      if (auto cut = t.find(" for request"); cut != std::string::npos) t.resize(cut);
      picked.push_back(t);
    }
    std::string out;
    for (const auto& p : picked) out += (out.empty() ? "" : "; ") + p;
    return out;
  }

 private:
  // VTK messages look like "ERROR: In /path/vtkFoo.cxx, line 12\nvtkFoo (0x...): text\n\n"
  // ("Warning: In", "Generic Warning: In" likewise). body() drops the location line.
  static std::string body(std::string msg) {
    const auto nl = msg.find('\n');
    if (nl != std::string::npos && msg.find(": In ") < nl) msg = msg.substr(nl + 1);
    return msg;
  }
  // The body without the "vtkFoo (0x...): " prefix, on one line, at most 300 characters.
  static std::string tidy(const std::string& raw) {
    std::string msg = body(raw);
    const auto tag = msg.find("): ");
    const auto paren = msg.find(" (0x");
    if (tag != std::string::npos && paren != std::string::npos && paren < tag && tag < 100) {
      msg = msg.substr(tag + 3);
    }
    std::string out;
    for (std::size_t i = 0; i < msg.size();) {
      const auto c = static_cast<unsigned char>(msg[i]);
      if (c >= 0x80) {  // keep valid UTF-8 (paths), replace anything else (echoed garbage)
        const std::size_t len = (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3
                                : (c & 0xF8) == 0xF0 ? 4 : 0;
        bool valid = len != 0 && i + len <= msg.size();
        for (std::size_t k = 1; valid && k < len; ++k) {
          valid = (static_cast<unsigned char>(msg[i + k]) & 0xC0) == 0x80;
        }
        if (valid) {
          out.append(msg, i, len);
          i += len;
        } else {
          out += '?';
          ++i;
        }
        continue;
      }
      char ch = (c < 0x20 || c == 0x7F) ? ' ' : static_cast<char>(c);
      ++i;
      if (ch == ' ' && (out.empty() || out.back() == ' ')) continue;
      out += ch;
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    if (out.size() > 300) out = out.substr(0, 300) + "...";
    return out;
  }

  std::unique_lock<std::mutex> lock_;
  vtkOutputWindow* previous_ = nullptr;
  vtkSmartPointer<CaptureOutputWindow> capture_;
  int previousWarningDisplay_ = 1;
  vtkLogger::Verbosity previousStderr_ = vtkLogger::VERBOSITY_INFO;
};

}  // namespace peakcast::io::vtkcapture
