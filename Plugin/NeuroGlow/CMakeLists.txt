set(CMAKE_AUTOMOC ON)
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
  UI_INTERFACES ${dock_interfaces}
  SOURCES ${dock_sources} pqNeuroGlowDockWindow.cxx pqNeuroGlowDockWindow.h
  XML_DOCUMENTATION ON)
target_link_libraries(NeuroGlow PRIVATE NeuroGlowWidgets NeuroGlowSession NeuroGlow::Session NeuroGlow::Representation
  ParaView::pqApplicationComponents ParaView::RemotingViews)
# QT_NO_KEYWORDS: the Logic headers use `signals` as a name (Qt code says Q_SIGNALS)
target_compile_definitions(NeuroGlow PRIVATE QT_NO_KEYWORDS NEUROGLOW_PRESET_DIR="${NEUROGLOW_PRESETS}")
target_compile_options(NeuroGlow PRIVATE ${NEUROGLOW_WARNINGS})
