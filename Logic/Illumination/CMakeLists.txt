# Logic/Illumination: local ambient occlusion, AL from the T1 and AE from the fMRI emission.
add_library(NeuroGlowIllumination STATIC
  LaoSettings.cxx
  RayDirections.cxx
  OpticalFields.cxx
  GridCoarsening.cxx
  EmissionClusters.cxx
  LaoReference.cxx
  ShearedRayLao.cxx
  AmbientOcclusionVolume.cxx
  GlowLighting.cxx
  GlowLightingWorker.cxx)
target_include_directories(NeuroGlowIllumination PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowIllumination PRIVATE ${NEUROGLOW_WARNINGS})
find_package(Threads REQUIRED)
target_link_libraries(NeuroGlowIllumination PUBLIC NeuroGlowCore VTK::CommonCore PRIVATE Threads::Threads)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
