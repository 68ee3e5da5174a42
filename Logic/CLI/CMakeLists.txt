# The `neuroglow` command: a thin front over the Logic libraries.
add_executable(neuroglow
  main.cxx
  InfoCommand.cxx
  SimulateCommand.cxx
  ActivityCommand.cxx
  LaoCommand.cxx)
target_compile_options(neuroglow PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(neuroglow PRIVATE NeuroGlowCore NeuroGlowSimulation NeuroGlowActivity NeuroGlowIllumination
  CLI11::CLI11 nlohmann_json::nlohmann_json)
# Presets the commands default to (the source tree; an installed build would point at its share/).
target_compile_definitions(neuroglow PRIVATE NEUROGLOW_PRESET_DIR="${PROJECT_SOURCE_DIR}/Resources/Presets")
install(TARGETS neuroglow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
