neuroglow_add_logic_test(NeuroGlowExportTests
  SOURCES ExportFixtures.cxx DicomSeriesWriterTest.cxx SessionDicomExportTest.cxx PacsSenderTest.cxx
  LIBS NeuroGlowExport)
target_link_libraries(NeuroGlowExportTests PRIVATE DCMTK::dcmdata nlohmann_json::nlohmann_json)
target_include_directories(NeuroGlowExportTests SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
target_link_libraries(NeuroGlowExportTests PRIVATE gdcmMSFF)
target_compile_definitions(NeuroGlowExportTests PRIVATE NEUROGLOW_PRESET_DIR="${NEUROGLOW_PRESETS}")
