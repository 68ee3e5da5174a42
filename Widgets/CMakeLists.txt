# Widgets: Qt5 widgets for the operator (no ParaView), used by the plugin's dock window.
set(CMAKE_AUTOMOC ON)
add_library(NeuroGlowWidgets STATIC SessionPanel.cxx SessionPanel.h MotionPlot.cxx MotionPlot.h
  TimeCoursePlot.cxx TimeCoursePlot.h DesignPlot.cxx DesignPlot.h SliceMosaicView.cxx SliceMosaicView.h
  SubjectDisplay.cxx SubjectDisplay.h)
target_include_directories(NeuroGlowWidgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowWidgets PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowWidgets PUBLIC Qt5::Widgets)
target_compile_definitions(NeuroGlowWidgets PUBLIC QT_NO_KEYWORDS) # Q_SIGNALS, Q_EMIT: Logic headers say `signals`

if(NEUROGLOW_BUILD_TESTING)
  find_package(Qt5 REQUIRED COMPONENTS Test)
  add_executable(NeuroGlowWidgetsTests Testing/SessionPanelTest.cxx Testing/SessionViewsTest.cxx
    Testing/DesignPlotTest.cxx Testing/SubjectFeedbackTest.cxx)
  target_compile_options(NeuroGlowWidgetsTests PRIVATE ${NEUROGLOW_WARNINGS})
  target_link_libraries(NeuroGlowWidgetsTests PRIVATE NeuroGlowWidgets Qt5::Test GTest::gtest)
  gtest_discover_tests(NeuroGlowWidgetsTests DISCOVERY_TIMEOUT 60)
endif()
