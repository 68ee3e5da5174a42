neuroglow_add_logic_test(NeuroGlowFeedbackTests
  SOURCES RegionOfInterestTest.cxx FeedbackSignalTest.cxx FeedbackSenderTest.cxx LiveFeedbackTest.cxx FeedbackOptionsTest.cxx ScannerTriggersTest.cxx
  LIBS NeuroGlowFeedback nlohmann_json::nlohmann_json)
target_include_directories(NeuroGlowFeedbackTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
target_link_libraries(NeuroGlowFeedbackTests PRIVATE util) # openpty: a real pseudo-terminal for the serial trigger
