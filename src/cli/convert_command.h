// peakcast convert: a data set as a package ships it (NIfTI, classic NetCDF, VTK unstructured
// grid) → a peakcast volume (raw + JSON sidecar, or .vti) with its provenance and checksums
// (src/io/convert.h; data_gen/real/ uses it for the Debian data packages).
#pragma once

#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace peakcast::cli {

struct ConvertArgs {
  std::string source;
  std::string output;  ///< .json (raw + sidecar) or .vti
  std::string fields;  ///< comma-separated
  std::string vorticityOf;
  std::string resampleDims, expectDims;  ///< "X,Y,Z"
  std::string package, packageVersion, licence, sourceName;
  bool flipZ = false;
  bool quiet = false;
};

/// Registers the `convert` subcommand on `app`, filling `args` when it is parsed.
CLI::App* addConvertCommand(CLI::App& app, ConvertArgs& args);

/// Runs it; returns the exit code (0, 2 bad input, 1 other failure). Nothing is written on
/// failure.
int runConvert(const ConvertArgs& args);

}  // namespace peakcast::cli
