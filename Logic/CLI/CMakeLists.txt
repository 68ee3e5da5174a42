# The `neuroglow` command: a thin front over the Logic libraries.
add_executable(neuroglow
  main.cxx
  InfoCommand.cxx
  SimulateCommand.cxx
  ActivityCommand.cxx)
target_compile_options(neuroglow PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(neuroglow PRIVATE NeuroGlowCore NeuroGlowSimulation NeuroGlowActivity
  CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS neuroglow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
