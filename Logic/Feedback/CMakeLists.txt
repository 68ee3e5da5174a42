# Logic/Feedback: neurofeedback: regions of interest on the fMRI grid, the value per volume,
# its transport to the stimulus program (UDP/TCP JSON lines) and the scanner trigger pulses.
add_library(NeuroGlowFeedback STATIC
  RegionOfInterest.cxx
  FeedbackSignal.cxx
  FeedbackSender.cxx
  LiveFeedback.cxx
  FeedbackOptions.cxx
  ScannerTriggers.cxx)
target_include_directories(NeuroGlowFeedback PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowFeedback PRIVATE ${NEUROGLOW_WARNINGS})
find_package(Threads REQUIRED)
target_link_libraries(NeuroGlowFeedback PUBLIC NeuroGlowCore PUBLIC nlohmann_json::nlohmann_json PRIVATE Threads::Threads)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
