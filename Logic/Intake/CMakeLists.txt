# Logic/Intake: live fMRI sources behind one interface (replay, watched folder, OpenIGTLink)
# and the session recorder. DICOM through GDCM, IGTL messages through libopenigtlink.
find_package(GDCM REQUIRED)
find_package(OpenIGTLink REQUIRED)
find_package(OpenSSL REQUIRED)

add_library(NeuroGlowIntake STATIC
  Source.cxx
  AcquisitionOrder.cxx
  SeriesGuard.cxx
  DicomValues.cxx
  DicomStructure.cxx
  DicomSliceStack.cxx
  DicomLayouts.cxx
  DicomDecode.cxx
  DicomWorkerWire.cxx
  DicomFile.cxx
  DicomIdentity.cxx
  DicomDirectory.cxx
  AnatomySeries.cxx
  AnatomyReader.cxx
  ChildProcessWorker.cxx
  SiemensCsaHeader.cxx
  SliceAssembler.cxx
  FolderWatcher.cxx
  FolderSource.cxx
  ReplaySource.cxx
  IgtlImageCodec.cxx
  IgtlServerSource.cxx
  IgtlSender.cxx
  VoxelDigest.cxx
  Recorder.cxx)
target_include_directories(NeuroGlowIntake PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(NeuroGlowIntake SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS} ${OpenIGTLink_INCLUDE_DIRS})
target_compile_options(NeuroGlowIntake PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowIntake
  PUBLIC NeuroGlowCore
  PRIVATE gdcmMSFF ${OpenIGTLink_LIBRARIES} OpenSSL::Crypto nlohmann_json::nlohmann_json Threads::Threads)
find_package(Threads REQUIRED)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
