// NeuroGlow: after the ray loop. Keeps every ng_* uniform in use in every NG_* variant
// (VTK reports an error for a custom uniform the GLSL compiler removed). The condition
// never holds (opacity is never negative) but the compiler cannot know; it runs once per
// pixel, not per sample.
if (g_fragColor.a < -1.0)
{
  g_fragColor += texture3D(ng_ambientLight, vec3(0.5)) + texture3D(ng_ambientEmission, vec3(0.5)).rgbr +
    texture3D(ng_emission, vec3(0.5)).rgbr +
    vec4(ng_diffuse + ng_specular + ng_specularPower + ng_ambient + ng_alphaMin + ng_emissionThreshold +
      float(ng_clipPlaneCount) + ng_clipPlanes[0].x + ng_emissionScale.x + ng_emissionOffset.x +
      ng_ambientEmissionScale.x + ng_ambientEmissionOffset.x + ng_textureToWorld[0][0] +
      ng_textureToActivity[0][0] + ng_textureExtentMm.x + ng_texelStep.x + ng_voxelMm.x + ng_activityTexMin.x +
      ng_activityTexMax.x);
}
