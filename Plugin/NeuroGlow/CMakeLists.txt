set(CMAKE_AUTOMOC ON)
# The panel's events file read through Logic into the panel's plain design (the dock's glue,
# a library of its own so that its test needs no ParaView).
add_library(NeuroGlowPanelDesign STATIC PanelDesign.cxx PanelDesign.h)
target_include_directories(NeuroGlowPanelDesign PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowPanelDesign PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowPanelDesign PUBLIC NeuroGlowWidgets NeuroGlowCore)

# One participant's run of the user study (issue #22): Logic/Study's manifest and answer log
# around the Qt-only StudyWindow, for the plugin's menu and for neuroglow-study (which
# `neuroglow study run` runs, so it is built beside neuroglow), no ParaView.
add_library(NeuroGlowStudyRun STATIC StudyRun.cxx StudyRun.h)
target_include_directories(NeuroGlowStudyRun PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowStudyRun PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowStudyRun PUBLIC NeuroGlowWidgets NeuroGlowStudy)
add_executable(neuroglow-study StudyTool.cxx)
target_compile_options(neuroglow-study PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(neuroglow-study PRIVATE NeuroGlowStudyRun)
set_target_properties(neuroglow-study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/Logic/CLI)
install(TARGETS neuroglow-study RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

paraview_plugin_add_action_group(
  CLASS_NAME pqNeuroGlowStudyActions
  GROUP_NAME "MenuBar/NeuroGlow"
  INTERFACES study_interfaces
  SOURCES study_sources)

paraview_plugin_add_dock_window(
  CLASS_NAME pqNeuroGlowDockWindow
  DOCK_AREA Right
  INTERFACES dock_interfaces
  SOURCES dock_sources)

paraview_add_plugin(NeuroGlow
  VERSION "${PROJECT_VERSION}"
  MODULES NeuroGlow::Reader NeuroGlow::Representation NeuroGlow::Session
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Reader/vtk.module" "${CMAKE_CURRENT_SOURCE_DIR}/Representation/vtk.module"
    "${CMAKE_CURRENT_SOURCE_DIR}/Session/vtk.module"
  SERVER_MANAGER_XML NeuroGlowReader.xml NeuroGlowRepresentation.xml NeuroGlowSession.xml
  UI_INTERFACES ${dock_interfaces} ${study_interfaces}
  SOURCES ${dock_sources} pqNeuroGlowDockWindow.cxx pqNeuroGlowDockWindow.h
    SessionProxyOutputs.cxx SessionProxyOutputs.h
    ${study_sources} pqNeuroGlowStudyActions.cxx pqNeuroGlowStudyActions.h
  XML_DOCUMENTATION ON)
target_link_libraries(NeuroGlow PRIVATE NeuroGlowWidgets NeuroGlowPanelDesign NeuroGlowStudyRun NeuroGlowSession NeuroGlow::Session
  NeuroGlow::Representation ParaView::pqApplicationComponents ParaView::RemotingViews)
# QT_NO_KEYWORDS: the Logic headers use `signals` as a name (Qt code says Q_SIGNALS)
target_compile_definitions(NeuroGlow PRIVATE QT_NO_KEYWORDS NEUROGLOW_PRESET_DIR="${NEUROGLOW_PRESETS}")
target_compile_options(NeuroGlow PRIVATE ${NEUROGLOW_WARNINGS})

if(NEUROGLOW_BUILD_TESTING)
  find_package(Qt5 REQUIRED COMPONENTS Test)
  add_executable(NeuroGlowPanelDesignTests Testing/PanelDesignTest.cxx)
  target_include_directories(NeuroGlowPanelDesignTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
  target_compile_definitions(NeuroGlowPanelDesignTests PRIVATE NEUROGLOW_DATA_DIR="${NEUROGLOW_DATA_DIR}")
  target_compile_options(NeuroGlowPanelDesignTests PRIVATE ${NEUROGLOW_WARNINGS})
  target_link_libraries(NeuroGlowPanelDesignTests PRIVATE NeuroGlowPanelDesign Qt5::Test GTest::gtest)
  gtest_discover_tests(NeuroGlowPanelDesignTests DISCOVERY_TIMEOUT 60)

  add_executable(StudyRunTests Testing/StudyRunTest.cxx)
  target_include_directories(StudyRunTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
  target_compile_definitions(StudyRunTests PRIVATE NEUROGLOW_DATA_DIR="${NEUROGLOW_DATA_DIR}")
  target_compile_options(StudyRunTests PRIVATE ${NEUROGLOW_WARNINGS})
  target_link_libraries(StudyRunTests PRIVATE NeuroGlowStudyRun Qt5::Test GTest::gtest)
  gtest_discover_tests(StudyRunTests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endif()
