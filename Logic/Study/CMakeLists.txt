# Logic/Study: the kit for the paper's user study (issue #22) and others like it. The study's
# truth, the answers log and the scores (NeuroGlowStudy: no rendering, so the Qt study window
# links it alone), and the making of the stimuli with the product's renderers
# (NeuroGlowStudyMake).
find_package(Boost REQUIRED) # Boost.Math (header-only): the normal quantile of d'
add_library(NeuroGlowStudy STATIC
  StudyFiles.cxx
  StudyManifest.cxx
  AnswerLog.cxx
  StudyStatistics.cxx
  StudyScore.cxx
  StudyChart.cxx
  StudyResults.cxx)
target_include_directories(NeuroGlowStudy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowStudy PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowStudy
  PUBLIC NeuroGlowSession NeuroGlowCore
  PRIVATE NeuroGlowActivity NeuroGlowReport nlohmann_json::nlohmann_json Boost::headers VTK::RenderingFreeType VTK::CommonDataModel)

add_library(NeuroGlowStudyMake STATIC
  StudyPatterns.cxx
  StudyMake.cxx)
target_include_directories(NeuroGlowStudyMake PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowStudyMake PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowStudyMake
  PUBLIC NeuroGlowStudy
  PRIVATE NeuroGlowReport NeuroGlowSimulation NeuroGlowRegistration NeuroGlowIntake)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
