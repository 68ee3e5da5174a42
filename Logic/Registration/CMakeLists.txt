# Logic/Registration: motion correction and MI co-registration (ITK v4), resampling.
add_library(NeuroGlowRegistration STATIC
  RegistrationViews.cxx
  BrainMask.cxx
  MotionMeasures.cxx
  HalfResolution.cxx
  SampledRigidRegistration.cxx
  MotionCorrector.cxx
  Coregistration.cxx
  TransformVolume.cxx
  MaskMorphology.cxx
  BrainExtraction.cxx)
target_include_directories(NeuroGlowRegistration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# All ITK registration templates live in this one object library (see ItkRegistration.h).
add_library(NeuroGlowItkRegistration OBJECT ItkRegistration.cxx)
target_include_directories(NeuroGlowItkRegistration SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_compile_options(NeuroGlowItkRegistration PRIVATE ${NEUROGLOW_WARNINGS})
target_sources(NeuroGlowRegistration PRIVATE $<TARGET_OBJECTS:NeuroGlowItkRegistration>)
target_compile_options(NeuroGlowRegistration PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowRegistration PUBLIC NeuroGlowCore PRIVATE ${ITK_LIBRARIES})

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
