// peakcast — where the test suite finds the source tree and the peakcast binary. Force-included
// into every test file (tests/CMakeLists.txt); the paths themselves are compiled into
// test_util.cpp alone, so the other test files' commands do not depend on where the tree is
// checked out and a compiler cache reuses them across clones (CMakeLists.txt, ccache).
#pragma once

namespace peakcast::test {
const char* sourceDir();  ///< the repository root
const char* binPath();    ///< the peakcast executable under test
}  // namespace peakcast::test

#define PEAKCAST_SOURCE_DIR (::peakcast::test::sourceDir())
#define PEAKCAST_BIN (::peakcast::test::binPath())
