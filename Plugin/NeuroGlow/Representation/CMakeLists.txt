set(classes vtkNeuroGlowVolumeRepresentation vtkNeuroGlowMap vtkNeuroGlowRenderingInformation)
vtk_module_add_module(NeuroGlow::Representation CLASSES ${classes})
vtk_module_link(NeuroGlow::Representation PRIVATE NeuroGlowRendering)
vtk_module_compile_options(NeuroGlow::Representation PRIVATE ${NEUROGLOW_WARNINGS})
