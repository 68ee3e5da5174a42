# Logic/Activity: sliding-window restricted CCA (Eigen) with five spatial filters, GLM baseline.
find_package(Boost REQUIRED) # Boost.Math (header-only): chi-square and Student t tails
add_library(NeuroGlowActivity STATIC
  SpatialFilterBank.cxx
  SlidingWindowMoments.cxx
  CcaBound.cxx
  CcaBlockSolver.cxx
  RestrictedCca.cxx
  Significance.cxx
  SlidingWindowActivity.cxx
  OffTaskNull.cxx
  NoiseAutocorrelation.cxx)
target_include_directories(NeuroGlowActivity PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The per-block kernels: square roots without errno (so that they vectorise: vsqrtpd), and
# no note about the ABI of the 32-byte vector type they use internally (never passed across
# a function boundary that is not inlined).
set_source_files_properties(CcaBound.cxx CcaBlockSolver.cxx RestrictedCca.cxx SlidingWindowMoments.cxx PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-Wno-psabi")
target_compile_options(NeuroGlowActivity PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowActivity PUBLIC NeuroGlowCore PRIVATE Boost::headers)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
