# Logic/Activity: sliding-window restricted CCA (Eigen) with five spatial filters, GLM baseline.
find_package(Boost REQUIRED) # Boost.Math (header-only): chi-square and Student t tails
add_library(NeuroGlowActivity STATIC
  SpatialFilterBank.cxx
  SlidingWindowMoments.cxx
  RestrictedCca.cxx
  Significance.cxx
  SlidingWindowActivity.cxx)
target_include_directories(NeuroGlowActivity PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowActivity PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowActivity PUBLIC NeuroGlowCore PRIVATE Boost::headers)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
