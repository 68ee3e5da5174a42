# Logic/Report: the session report (one self-contained HTML file a clinician files and a
# neurofeedback paper cites): the session folder read into one model, its activated clusters
# with atlas labels, plots as inline SVG, the final map as a mosaic and two 3D views drawn by
# the glow mapper.
add_library(NeuroGlowReport STATIC
  SessionReport.cxx
  ReportTables.cxx
  ActivatedClusters.cxx
  AtlasLookup.cxx
  SvgChart.cxx
  ReportImages.cxx
  GlowPicture.cxx
  HtmlReportWriter.cxx)
target_include_directories(NeuroGlowReport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowReport PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowReport
  PUBLIC NeuroGlowSession NeuroGlowSimulation NeuroGlowRendering NeuroGlowIntake NeuroGlowCore
  PRIVATE nlohmann_json::nlohmann_json VTK::IOImage)
# The software version the report names (CMake's project version).
target_compile_definitions(NeuroGlowReport PRIVATE NEUROGLOW_VERSION="${PROJECT_VERSION}")

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
