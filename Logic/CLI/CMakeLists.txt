# The `neuroglow` command: a thin front over the Logic libraries.
add_executable(neuroglow
  main.cxx
  InfoCommand.cxx
  T1Command.cxx
  SimulateCommand.cxx
  ActivityCommand.cxx
  AnalysisFlags.cxx
  LaoCommand.cxx
  RenderCommand.cxx
  RegistrationCommands.cxx
  IntakeCommands.cxx
  SessionCommand.cxx
  DicomExportCommand.cxx
  ReportCommand.cxx
  StudyCommand.cxx
  Interruption.cxx)
target_compile_options(neuroglow PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(neuroglow PRIVATE NeuroGlowCore NeuroGlowSimulation NeuroGlowActivity NeuroGlowIllumination NeuroGlowRendering NeuroGlowRegistration NeuroGlowIntake NeuroGlowSession NeuroGlowReport NeuroGlowExport NeuroGlowStudy NeuroGlowStudyMake
  CLI11::CLI11 nlohmann_json::nlohmann_json)
# Presets the commands default to (NEUROGLOW_PRESETS: the source tree, or share/neuroglow in a package).
target_compile_definitions(neuroglow PRIVATE NEUROGLOW_PRESET_DIR="${NEUROGLOW_PRESETS}")
# VTK's object factories (the OpenGL render window, the volume mapper's OpenGL classes).
vtk_module_autoinit(TARGETS neuroglow MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::RenderingUI)
install(TARGETS neuroglow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
