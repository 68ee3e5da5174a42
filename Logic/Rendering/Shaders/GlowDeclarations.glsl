//VTK::Shading::Dec
// NeuroGlow: helpers of the glow shading (GlowShading.glsl). The ng_* uniforms are the
// mapper's custom uniforms (declared by VTK above; the two samplers are redeclared by
// GlowShaderSource). Frames: "texture" = the T1 texture's [0,1]^3 coordinates (g_dataPos);
// "grid mm" = the T1 grid's axes scaled to millimetres (an orthonormal frame, so angles
// there are angles in the world); "world" = RAS millimetres.

// Per ray (set before the loop, see GlowShaderSource): the step in mm and the viewing
// direction in the grid-mm frame.
float ngStepMm = 0.0;
vec3 ngViewDirection = vec3(0.0, 0.0, 1.0);

float ngMax3(vec3 v)
{
  return max(v.r, max(v.g, v.b));
}

// True when the world point lies on the removed side of any clip plane
// (plane p keeps dot(n, x) >= d, with ng_clipPlanes[p] = (n, d)).
bool ngClipped(vec3 worldPos)
{
  for (int p = 0; p < 6; ++p)
  {
    if (p < ng_clipPlaneCount && dot(ng_clipPlanes[p].xyz, worldPos) < ng_clipPlanes[p].w)
    {
      return true;
    }
  }
  return false;
}

// Central-difference gradient of the raw T1 texture in the grid-mm frame (any scale: only
// its direction is used).
vec3 ngGradient(vec3 texPos)
{
  vec3 dx = vec3(ng_texelStep.x, 0.0, 0.0);
  vec3 dy = vec3(0.0, ng_texelStep.y, 0.0);
  vec3 dz = vec3(0.0, 0.0, ng_texelStep.z);
  vec3 g = vec3(texture3D(in_volume[0], texPos + dx).r - texture3D(in_volume[0], texPos - dx).r,
    texture3D(in_volume[0], texPos + dy).r - texture3D(in_volume[0], texPos - dy).r,
    texture3D(in_volume[0], texPos + dz).r - texture3D(in_volume[0], texPos - dz).r);
  return g / ng_voxelMm;
}
