neuroglow_add_logic_test(NeuroGlowReportTests
  SOURCES ReportTest.cxx
  LIBS NeuroGlowReport)
target_link_libraries(NeuroGlowReportTests PRIVATE nlohmann_json::nlohmann_json)
