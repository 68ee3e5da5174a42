# Logic/Core: Volume and geometry (RAS mm), NIfTI I/O through ITK, transfer-function presets.
add_library(NeuroGlowCore STATIC
  Volume.cxx
  NiftiIO.cxx
  NiftiHeader.cxx
  TransferFunction.cxx
  VolumeImageData.cxx
  ParallelBackend.cxx
  Paradigm.cxx
  TaskDesign.cxx
  DesignFiles.cxx
  RigidTransform.cxx
  TransformFiles.cxx
  Resample.cxx
  NetworkEndpoint.cxx
  DurableFiles.cxx
  StoredType.cxx)
target_include_directories(NeuroGlowCore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The ITK boundary is its own object library: ITK's headers carry ITK's private copy of
# Eigen, which must not meet the system Eigen of the rest (see ItkNifti.h).
# Debian's ITK headers accept GCC only: the clang build of the fuzz targets compiles this
# one file with g++ and hands the object in (NEUROGLOW_ITK_NIFTI_OBJECT, Testing/Fuzz).
if(NEUROGLOW_ITK_NIFTI_OBJECT)
  target_sources(NeuroGlowCore PRIVATE ${NEUROGLOW_ITK_NIFTI_OBJECT})
else()
  add_library(NeuroGlowItkNifti OBJECT ItkNifti.cxx)
  target_include_directories(NeuroGlowItkNifti SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
  target_compile_options(NeuroGlowItkNifti PRIVATE ${NEUROGLOW_WARNINGS})
  target_sources(NeuroGlowCore PRIVATE $<TARGET_OBJECTS:NeuroGlowItkNifti>)
endif()
target_compile_options(NeuroGlowCore PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowCore
  PUBLIC Eigen3::Eigen VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore
  PRIVATE ${ITK_LIBRARIES} nlohmann_json::nlohmann_json ZLIB::ZLIB)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
