// peakcast gen: writes one of the synthetic scenario datasets of data_gen/ as raw + JSON or
// .vti; `peakcast gen --list` lists them.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace peakcast::cli {

struct GenArgs {
  std::string name;
  std::string dims;    ///< "X,Y,Z"; empty = the generator's full resolution
  bool small = false;  ///< the generator's small preset
  std::string seed = "1";
  std::vector<std::string> params;  ///< NAME=VALUE
  std::string output;
  bool list = false;
  bool quiet = false;
};

/// Registers the `gen` subcommand on `app`, filling `args` when it is parsed.
CLI::App* addGenCommand(CLI::App& app, GenArgs& args);

/// Runs it; returns the exit code (0, 2 bad input, 1 other failure).
int runGen(const GenArgs& args);

}  // namespace peakcast::cli
