# Plugin: ParaView glue only. Algorithms live in Logic/, Qt widgets in Widgets/.
# A ParaView plugin is a shared library that ParaView loads at run time (the Logic
# libraries it uses are static, linked in).
set(BUILD_SHARED_LIBS ON)
paraview_plugin_scan(
  PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/NeuroGlow/paraview.plugin"
  PROVIDES_PLUGINS neuroglow_plugins
  ENABLE_BY_DEFAULT ON)
paraview_plugin_build(
  PLUGINS ${neuroglow_plugins}
  RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY "paraview-5.11/plugins"
  PLUGINS_FILE_NAME "neuroglow.plugins.xml"
  AUTOLOAD ${neuroglow_plugins}
  ADD_INSTALL_RPATHS ON)
# ParaView's GUI reads the plugin lists named in paraview.conf beside its executable.
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/paraview.conf"
  "${CMAKE_INSTALL_FULL_LIBDIR}/paraview-5.11/plugins/neuroglow.plugins.xml\n")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/paraview.conf" DESTINATION ${CMAKE_INSTALL_BINDIR})
