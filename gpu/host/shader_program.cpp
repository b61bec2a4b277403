#include "gpu/host/shader_program.h"

#include <algorithm>
#include <cstring>
#include <regex>
#include <set>
#include <sstream>

namespace peakcast::gpu {

namespace {

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

Status expandInto(const std::string& name, const std::map<std::string, std::string>& files, ExpandedSource& out,
                  std::set<std::string>& seen, std::ostringstream& text) {
  const auto it = files.find(name);
  if (it == files.end()) return Status::failure("shader file '" + name + "' is not embedded");
  if (!seen.insert(name).second) return Status::ok();  // each file once (include guards)
  const int id = int(out.files.size());
  out.files.push_back(name);
  const std::vector<std::string> lines = splitLines(it->second);
  static const std::regex include(R"(^\s*#\s*include\s+"([^"]+)\"\s*$)");
  text << "#line 1 " << id << "\n";
  // `#ifdef __cplusplus` … (`#else` …) `#endif` at the top level of a file is C++ only
  // (pc_shared.h's prelude): dropped here, its #else branch kept, so no C++ include is seen.
  static const std::regex ifCpp(R"(^\s*#\s*ifdef\s+__cplusplus\s*$)");
  static const std::regex ifAny(R"(^\s*#\s*if.*$)");
  static const std::regex elseLine(R"(^\s*#\s*else\s*$)");
  static const std::regex endifLine(R"(^\s*#\s*endif.*$)");
  int cppDepth = 0;     // nesting inside an #ifdef __cplusplus block (0: outside)
  bool cppElse = false;  // in its #else branch
  for (std::size_t k = 0; k < lines.size(); ++k) {
    std::smatch m;
    if (cppDepth == 0 && std::regex_match(lines[k], ifCpp)) {
      cppDepth = 1;
      cppElse = false;
      text << "\n";
      continue;
    }
    if (cppDepth > 0) {
      if (std::regex_match(lines[k], ifAny)) ++cppDepth;
      else if (cppDepth == 1 && std::regex_match(lines[k], elseLine)) {
        cppElse = true;
        text << "\n";
        continue;
      } else if (std::regex_match(lines[k], endifLine) && --cppDepth == 0) {
        text << "\n";
        continue;
      }
      if (!cppElse) {
        text << "\n";  // keep line numbers
        continue;
      }
    }
    if (std::regex_match(lines[k], m, include)) {
      const std::string inc = m[1].str();
      if (!files.count(inc))
        return Status::badInput(name + ":" + std::to_string(k + 1) + ": #include \"" + inc + "\": no such shader file");
      if (Status s = expandInto(inc, files, out, seen, text); !s) return s;
      text << "#line " << (k + 2) << " " << id << "\n";
      continue;
    }
    text << lines[k] << "\n";
  }
  return Status::ok();
}

}  // namespace

Expected<ExpandedSource> expandShader(const std::string& root, const std::map<std::string, std::string>& files,
                                      const std::string& preamble) {
  ExpandedSource out;
  std::ostringstream text;
  text << "#version 450 core\n" << preamble << "\n";
  std::set<std::string> seen;
  if (Status s = expandInto(root, files, out, seen, text); !s) return s;
  out.text = text.str();
  return out;
}

std::string mapShaderLog(const std::string& log, const ExpandedSource& src,
                         const std::map<std::string, std::string>& files) {
  static const std::regex mesa(R"(^(\d+):(\d+)\((\d+)\):\s*(.*)$)");
  static const std::regex nvidia(R"(^(\d+)\((\d+)\)\s*:\s*(.*)$)");
  std::ostringstream out;
  for (const std::string& line : splitLines(log)) {
    std::smatch m;
    int file = -1, row = 0;
    std::string rest, col;
    if (std::regex_match(line, m, mesa)) {
      file = std::stoi(m[1]);
      row = std::stoi(m[2]);
      col = m[3];
      rest = m[4];
    } else if (std::regex_match(line, m, nvidia)) {
      file = std::stoi(m[1]);
      row = std::stoi(m[2]);
      rest = m[3];
    }
    if (file < 0 || file >= int(src.files.size())) {
      out << line << "\n";
      continue;
    }
    const std::string& name = src.files[std::size_t(file)];
    out << (name == "pc_shared.h" ? "src/glsl_shared/" : name == "generated_scene.glsl" ? "gpu/(generated)/" : "gpu/shaders/")
        << name << ":" << row << (col.empty() ? "" : ":" + col) << ": " << rest << "\n";
    const auto it = files.find(name);
    if (it != files.end()) {
      const std::vector<std::string> lines = splitLines(it->second);
      if (row >= 1 && row <= int(lines.size())) out << "    " << lines[std::size_t(row - 1)] << "\n";
    }
  }
  return out.str();
}

Expected<GLuint> buildComputeProgram(const GlApi& gl, const ExpandedSource& src,
                                     const std::map<std::string, std::string>& files) {
  const GLuint shader = gl.CreateShader(GL_COMPUTE_SHADER);
  const char* text = src.text.c_str();
  gl.ShaderSource(shader, 1, &text, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0, length = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  gl.GetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(std::size_t(std::max(length, 1)), '\0');
  gl.GetShaderInfoLog(shader, GLsizei(log.size()), nullptr, log.data());
  log.resize(std::strlen(log.c_str()));
  if (!ok) {
    gl.DeleteShader(shader);
    return Status::failure("GLSL compilation failed:\n" + mapShaderLog(log, src, files));
  }
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, shader);
  gl.LinkProgram(program);
  gl.DeleteShader(shader);
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    gl.GetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string plog(std::size_t(std::max(length, 1)), '\0');
    gl.GetProgramInfoLog(program, GLsizei(plog.size()), nullptr, plog.data());
    plog.resize(std::strlen(plog.c_str()));
    gl.DeleteProgram(program);
    return Status::failure("GLSL link failed:\n" + mapShaderLog(plog, src, files));
  }
  return program;
}

}  // namespace peakcast::gpu
