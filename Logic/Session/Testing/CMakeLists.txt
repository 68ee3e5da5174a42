neuroglow_add_logic_test(NeuroGlowSessionTests
  SOURCES LiveSessionTest.cxx SliceMosaicTest.cxx SessionOptionsTest.cxx SessionBrainTest.cxx
  LIBS NeuroGlowSession NeuroGlowSimulation)
target_include_directories(NeuroGlowSessionTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing
  ${PROJECT_SOURCE_DIR}/Logic/Registration/Testing ${PROJECT_SOURCE_DIR}/Logic/Intake/Testing)
target_sources(NeuroGlowSessionTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Intake/Testing/IntakeFixtures.cxx)
target_include_directories(NeuroGlowSessionTests SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
target_link_libraries(NeuroGlowSessionTests PRIVATE gdcmMSFF ZLIB::ZLIB VTK::IOImage)
target_compile_definitions(NeuroGlowSessionTests PRIVATE NEUROGLOW_PRESET_DIR="${NEUROGLOW_PRESETS}")
# SessionOptionsTest checks the plugin's property defaults against SessionOptions'.
target_compile_definitions(NeuroGlowSessionTests PRIVATE
  NEUROGLOW_SESSION_XML="${PROJECT_SOURCE_DIR}/Plugin/NeuroGlow/NeuroGlowSession.xml")
