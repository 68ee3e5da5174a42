# Logic/Simulation: realistic task-fMRI runs from a real T1 and an atlas, with ground truth.
add_library(NeuroGlowSimulation STATIC
  AtlasLabels.cxx
  TissueContrast.cxx
  RunSimulator.cxx
  SimulatedRunWriter.cxx)
target_include_directories(NeuroGlowSimulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowSimulation PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowSimulation PUBLIC NeuroGlowCore PRIVATE VTK::ImagingGeneral nlohmann_json::nlohmann_json)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
