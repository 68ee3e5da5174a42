neuroglow_add_logic_test(NeuroGlowSimulationTests
  SOURCES RunSimulatorTest.cxx
  LIBS NeuroGlowSimulation)
target_include_directories(NeuroGlowSimulationTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
