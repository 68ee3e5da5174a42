# Logic/Rendering: the glow mapper (VTK's GPU ray caster with NeuroGlow's shading).
# GLSL lives in Shaders/*.glsl, compiled in as C strings with vtk_encode_string (from VTK's config).
set(glow_shader_sources)
foreach(shader GlowDeclarations GlowShading GlowUniformsInUse)
  vtk_encode_string(
    INPUT "${CMAKE_CURRENT_SOURCE_DIR}/Shaders/${shader}.glsl"
    NAME ${shader}
    HEADER_OUTPUT header
    SOURCE_OUTPUT source)
  list(APPEND glow_shader_sources ${header} ${source})
endforeach()

add_library(NeuroGlowRendering STATIC
  TextureFrames.cxx
  GlowTextures.cxx
  GlowViewRequest.cxx
  ImageGlowLighting.cxx
  GlowShaderSource.cxx
  vtkNeuroGlowVolumeMapper.cxx
  ${glow_shader_sources})
target_include_directories(NeuroGlowRendering PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(NeuroGlowRendering PRIVATE ${NEUROGLOW_WARNINGS})
target_link_libraries(NeuroGlowRendering PUBLIC NeuroGlowIllumination NeuroGlowCore
  VTK::RenderingVolumeOpenGL2 VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingCore)

if(NEUROGLOW_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
