// VTK message capture (vtk_capture.h): the one definition of the output window's New().
#include "io/vtk_capture.h"

#include <vtkObjectFactory.h>

namespace peakcast::io::vtkcapture {

vtkStandardNewMacro(CaptureOutputWindow);

std::mutex& vtkReadMutex() {
  static std::mutex m;
  return m;
}

}  // namespace peakcast::io::vtkcapture
