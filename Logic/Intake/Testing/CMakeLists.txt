neuroglow_add_logic_test(NeuroGlowIntakeTests
  SOURCES IntakeFixtures.cxx DicomFileTest.cxx ChildProcessWorkerTest.cxx OrderingTest.cxx FolderSourceTest.cxx IgtlTest.cxx
    RecorderReplayTest.cxx DicomPartsTest.cxx AnatomyReaderTest.cxx DicomIdentityTest.cxx SeriesChoiceTest.cxx
  LIBS NeuroGlowIntake gdcmMSFF ZLIB::ZLIB)
target_include_directories(NeuroGlowIntakeTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
target_include_directories(NeuroGlowIntakeTests SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
