# Image tests need an X server: the listing and every test run under their own Xvfb
# (CROSSCOMPILING_EMULATOR is what gtest_discover_tests runs the executable through);
# the xvfb lock keeps them from competing with the other Xvfb tests for the two cores.
add_executable(NeuroGlowRenderingTests TextureFramesTest.cxx GlowMapperTest.cxx)
target_compile_options(NeuroGlowRenderingTests PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowRenderingTests PRIVATE NeuroGlowRendering NeuroGlowSimulation GTest::gtest_main)
target_include_directories(NeuroGlowRenderingTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
target_compile_definitions(NeuroGlowRenderingTests PRIVATE
  NEUROGLOW_DATA_DIR="${NEUROGLOW_DATA_DIR}"
  NEUROGLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  NEUROGLOW_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/Baselines"
  NEUROGLOW_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/Testing/Screenshots/rendering")
vtk_module_autoinit(TARGETS NeuroGlowRenderingTests
  MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::RenderingUI)
set_target_properties(NeuroGlowRenderingTests PROPERTIES
  CROSSCOMPILING_EMULATOR "${PROJECT_SOURCE_DIR}/Testing/Scripts/with-xvfb.sh")
gtest_discover_tests(NeuroGlowRenderingTests DISCOVERY_TIMEOUT 120 PROPERTIES RESOURCE_LOCK xvfb)
