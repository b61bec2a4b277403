# The conformance suite's library: suite.json, the check against the references, the reports
# and the renders that make the references (`peakcast conformance`; README.md there).
add_library(peakcast_conformance STATIC conformance.cpp)
target_include_directories(peakcast_conformance PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(peakcast_conformance PUBLIC peakcast_io)
