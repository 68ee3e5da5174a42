set(classes vtkNeuroGlowReader)
vtk_module_add_module(NeuroGlow::Reader CLASSES ${classes})
vtk_module_link(NeuroGlow::Reader PRIVATE NeuroGlowCore NeuroGlowIntake)
vtk_module_compile_options(NeuroGlow::Reader PRIVATE ${NEUROGLOW_WARNINGS})
