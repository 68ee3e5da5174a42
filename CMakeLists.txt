# NeuroGlow: real-time fMRI as light emission in a volume rendering of the patient's T1.
# One project: host-neutral Logic libraries, Qt widgets, the ParaView plugin, tests.
cmake_minimum_required(VERSION 3.16)
project(NeuroGlow VERSION 0.1.0 LANGUAGES C CXX) # C: ParaView's config looks for MPI_C

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON) # Logic libraries are static and linked into the plugin
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs) # before paraview_plugin_build
option(NEUROGLOW_BUILD_PLUGIN "Build the ParaView plugin" ON)
option(NEUROGLOW_BUILD_TESTING "Build the tests" ON)
option(NEUROGLOW_PACKAGE "Build for the Debian package (cpack -G DEB): presets read from the installed share/neuroglow" OFF)
set(NEUROGLOW_DATA_DIR "$ENV{HOME}/.cache/neuroglow/data" CACHE PATH
  "Cache of real test data (filled by Testing/Data/fetch-data.sh)")
# Where the CLI and the plugin find the transfer-function presets: the source tree in a
# development build, the installed copy in a package.
if(NEUROGLOW_PACKAGE)
  set(NEUROGLOW_PRESETS "${CMAKE_INSTALL_FULL_DATADIR}/neuroglow/Presets")
else()
  set(NEUROGLOW_PRESETS "${PROJECT_SOURCE_DIR}/Resources/Presets")
endif()

find_package(ParaView 5.11 REQUIRED)            # brings ParaView's bundled VTK (VTK::*)
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI
  ITKRegistrationMethodsv4 ITKOptimizersv4 ITKMetricsv4 ITKTransform ITKSmoothing ITKImageGrid
  ITKSpatialObjects ITKImageFunction ITKStatistics)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Qt5 REQUIRED COMPONENTS Widgets)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)

# Warnings on for our code only (third-party headers are included as SYSTEM).
set(NEUROGLOW_WARNINGS -Wall -Wextra)

if(NEUROGLOW_BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(Logic)
add_subdirectory(Widgets)
if(NEUROGLOW_BUILD_PLUGIN)
  add_subdirectory(Plugin)
endif()
if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()

# The Debian package (scripts/package.sh): the CLI on PATH, the plugin in ParaView's plugin
# folder, loaded at start through /usr/bin/paraview.conf (ParaView reads <app>.conf beside
# its executable: one plugin-list XML per line), the presets in share/neuroglow.
install(DIRECTORY Resources/Presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/neuroglow/Presets)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/neuroglow RENAME copyright)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME neuroglow)
set(CPACK_PACKAGE_VENDOR "NeuroGlow")
set(CPACK_PACKAGE_CONTACT "NeuroGlow developers <neuroglow@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Real-time fMRI shown as light emission in a volume rendering of the T1 (ParaView 5.11 plugin, CLI)")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON) # the libraries' packages, from what the binaries link
set(CPACK_DEBIAN_PACKAGE_DEPENDS "paraview (>= 5.11), paraview (<< 5.12)")
include(CPack)
