neuroglow_add_logic_test(NeuroGlowRegistrationTests
  SOURCES BrainExtractionTest.cxx MaskMorphologyTest.cxx SampledRigidRegistrationTest.cxx MotionMeasuresTest.cxx MotionCorrectorTest.cxx CoregistrationTest.cxx TransformVolumeTest.cxx
  LIBS NeuroGlowRegistration NeuroGlowSimulation)
target_include_directories(NeuroGlowRegistrationTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)

# Testing/Benchmarks/brain_extraction: time and Dice of ExtractBrain (run by its run_benchmark.py, not by ctest).
add_executable(NeuroGlowBrainExtractionBenchmark
  ${PROJECT_SOURCE_DIR}/Testing/Benchmarks/brain_extraction/brain_extraction_benchmark.cxx)
target_link_libraries(NeuroGlowBrainExtractionBenchmark PRIVATE NeuroGlowRegistration)
target_compile_options(NeuroGlowBrainExtractionBenchmark PRIVATE ${NEUROGLOW_WARNINGS})
