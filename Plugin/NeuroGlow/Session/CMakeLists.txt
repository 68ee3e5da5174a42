set(classes vtkNeuroGlowSession)
vtk_module_add_module(NeuroGlow::Session CLASSES ${classes}
  SOURCES SessionOutputs.cxx PRIVATE_HEADERS SessionOutputs.h)
vtk_module_link(NeuroGlow::Session PRIVATE NeuroGlowSession NeuroGlowReport NeuroGlowCore)
vtk_module_compile_options(NeuroGlow::Session PRIVATE ${NEUROGLOW_WARNINGS})
