# Host-neutral libraries: plain C++17 with VTK, ITK and Eigen; no Qt, no ParaView headers.
# Each library has its tests in its own Testing/ folder.

# neuroglow_add_logic_test(NAME SOURCES... LIBS ...): one GoogleTest executable, discovered by ctest.
function(neuroglow_add_logic_test name)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_compile_options(${name} PRIVATE ${NEUROGLOW_WARNINGS})
  target_link_libraries(${name} PRIVATE ${arg_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    NEUROGLOW_DATA_DIR="${NEUROGLOW_DATA_DIR}"
    NEUROGLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(Core)
add_subdirectory(Simulation)
add_subdirectory(Registration)
add_subdirectory(Intake)
add_subdirectory(Activity)
add_subdirectory(Feedback)
add_subdirectory(Illumination)
add_subdirectory(Rendering)
add_subdirectory(Session)
add_subdirectory(Report)
add_subdirectory(Export)
add_subdirectory(Study)
add_subdirectory(CLI)
