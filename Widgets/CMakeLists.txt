# Widgets: Qt5 widgets for the operator (no ParaView), used by the plugin's dock window.
set(CMAKE_AUTOMOC ON)
add_library(NeuroGlowWidgets STATIC SessionPanel.cxx SessionPanel.h MotionPlot.cxx MotionPlot.h
  TimeCoursePlot.cxx TimeCoursePlot.h DesignPlot.cxx DesignPlot.h SliceMosaicView.cxx SliceMosaicView.h
  SubjectDisplay.cxx SubjectDisplay.h ScreenPlacement.cxx ScreenPlacement.h BrowseField.cxx BrowseField.h FeedbackControls.cxx FeedbackControls.h
  StudyWindow.cxx StudyWindow.h StudySetupDialog.cxx StudySetupDialog.h)
target_include_directories(NeuroGlowWidgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowWidgets PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowWidgets PUBLIC Qt5::Widgets)
target_compile_definitions(NeuroGlowWidgets PUBLIC QT_NO_KEYWORDS) # Q_SIGNALS, Q_EMIT: Logic headers say `signals`

# The session report as a PDF (Qt's PDF writer; SVG charts drawn by QtSvg): a library the
# plugin can call in-process, and the tool `neuroglow report` names, installed beside neuroglow.
find_package(Qt5 REQUIRED COMPONENTS Svg)
add_library(NeuroGlowReportPdf STATIC ReportPdfWriter.cxx ReportPdfWriter.h)
target_include_directories(NeuroGlowReportPdf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(NeuroGlowReportPdf PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowReportPdf PUBLIC Qt5::Gui Qt5::Svg)
add_executable(neuroglow-report-pdf ReportPdfTool.cxx)
target_compile_options(neuroglow-report-pdf PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(neuroglow-report-pdf PRIVATE NeuroGlowReportPdf)
install(TARGETS neuroglow-report-pdf RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(NEUROGLOW_BUILD_TESTING)
  find_package(Qt5 REQUIRED COMPONENTS Test)
  add_executable(NeuroGlowWidgetsTests Testing/SessionPanelTest.cxx Testing/SessionViewsTest.cxx
    Testing/DesignPlotTest.cxx Testing/SubjectFeedbackTest.cxx Testing/StudyWindowTest.cxx)
  target_compile_options(NeuroGlowWidgetsTests PRIVATE ${NEUROGLOW_WARNINGS})
  target_link_libraries(NeuroGlowWidgetsTests PRIVATE NeuroGlowWidgets Qt5::Test GTest::gtest)
  gtest_discover_tests(NeuroGlowWidgetsTests DISCOVERY_TIMEOUT 60)
endif()
