neuroglow_add_logic_test(NeuroGlowIlluminationTests
  SOURCES IlluminationTest.cxx
  LIBS NeuroGlowIllumination)
target_include_directories(NeuroGlowIlluminationTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)

neuroglow_add_logic_test(NeuroGlowLightingTests
  SOURCES GlowLightingTest.cxx
  LIBS NeuroGlowIllumination)
target_include_directories(NeuroGlowLightingTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
