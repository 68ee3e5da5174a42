# Logic/Session: the live pipeline (source -> recorder -> motion correction -> window -> CCA ->
# the shown map -> its lighting: cE, AE, on the lighting's own thread) on a worker thread, immutable status snapshots, the exports at the end.
add_library(NeuroGlowSession STATIC
  SessionPipeline.cxx
  SessionExports.cxx
  SliceMosaic.cxx
  TimingsLog.cxx
  RunQuality.cxx
  LiveSession.cxx
  SessionOptions.cxx
  SessionFeedback.cxx
  GlowGrading.cxx)
target_include_directories(NeuroGlowSession PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowSession PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowSession
  PUBLIC NeuroGlowIntake NeuroGlowRegistration NeuroGlowActivity NeuroGlowIllumination NeuroGlowFeedback
  PRIVATE nlohmann_json::nlohmann_json VTK::IOImage)
# The presets SessionOptions default to (NEUROGLOW_PRESETS: the source tree, or share/neuroglow in a package).
target_compile_definitions(NeuroGlowSession PRIVATE NEUROGLOW_PRESET_DIR="${NEUROGLOW_PRESETS}")

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
