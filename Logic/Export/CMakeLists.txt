# Logic/Export: a finished session's results as DICOM in the T1's study and frame of
# reference (the maps on the T1 grid, an RGB fusion, secondary captures), a manifest of what
# was written, and C-STORE of it to a PACS. DCMTK for both writing and sending: DcmSCU
# reports each association failure (refused, rejected with its reason, timed out) as an
# OFCondition text a person can act on, where GDCM's CompositeNetworkFunctions returns a bool.
# The 3D captures are the session report's views (GlowPicture.h), drawn once for both.
find_package(DCMTK REQUIRED CONFIG)
find_package(OpenSSL REQUIRED)

add_library(NeuroGlowExport STATIC
  DicomSeriesWriter.cxx
  FusionImage.cxx
  SessionResult.cxx
  DicomManifest.cxx
  SessionDicomExport.cxx
  PacsSender.cxx)
target_include_directories(NeuroGlowExport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowExport PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowExport
  PUBLIC NeuroGlowReport NeuroGlowSession NeuroGlowRendering NeuroGlowIntake NeuroGlowCore
  PRIVATE DCMTK::dcmnet DCMTK::dcmdata DCMTK::ofstd OpenSSL::Crypto nlohmann_json::nlohmann_json VTK::IOImage)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
