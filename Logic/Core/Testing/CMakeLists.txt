neuroglow_add_logic_test(NeuroGlowCoreTests
  SOURCES VolumeTest.cxx NiftiIOTest.cxx TransferFunctionTest.cxx ParadigmTest.cxx TaskDesignTest.cxx TransformFilesTest.cxx
  LIBS NeuroGlowCore)
