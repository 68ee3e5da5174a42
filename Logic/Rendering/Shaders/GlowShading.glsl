// NeuroGlow: one sample of the glow ray caster (replaces VTK's shading block; never write
// VTK's tag names in these comments: VTK would replace them here too).
// Source at a sample (docs/method.md): g = A + kd (L.N) c + ks (N.H)^p c, A = (AL + AE) c + cE.
// The T1's terms scatter light, so they are weighted by the step's opacity alpha (VTK's
// table is already corrected for the step length); the emission cE (per mm) is a source of
// its own and adds cE * step(mm), occluded only by what lies in front of it. cE is the
// activity through the fMRI->T1 matrix and the emission TF at the T1 voxels (computed once
// per activity map), trilinear in between.
// Visibility enhancement inside the fMRI field of view: alpha *= clamp(e / e_thr, alpha_min, 1),
// e = the brightest channel of cE. Headlight: L = V = H = minus the ray direction.
// The NG_* switches are compile-time (GlowShaderSource writes them): Mesa's software
// rasteriser pays for code in a branch that is not taken, so each mode gets its own shader.
if (!g_skip)
{
  vec4 scalar = texture3D(in_volume[0], g_dataPos);
  scalar.r = scalar.r * in_volume_scale[0].r + in_volume_bias[0].r;
  scalar = vec4(scalar.r);
  float alpha = computeOpacity(scalar);
  vec3 source = vec3(0.0);

#if NG_ACTIVITY
  // cE comes precomputed on the box of T1 voxels that may glow (outside it there is none);
  // visibility enhancement also needs the fMRI field of view, tested through the matrix.
  vec3 emission = vec3(0.0);
  vec3 emissionPos = g_dataPos * ng_emissionScale + ng_emissionOffset;
  if (all(greaterThanEqual(emissionPos, vec3(0.0))) && all(lessThanEqual(emissionPos, vec3(1.0))))
  {
    emission = texture3D(ng_emission, emissionPos).rgb;
  }
#if NG_VISIBILITY
  vec3 a = (ng_textureToActivity * vec4(g_dataPos, 1.0)).xyz;
  bool inFieldOfView = all(greaterThanEqual(a, ng_activityTexMin)) && all(lessThanEqual(a, ng_activityTexMax));
#endif
#endif

#if NG_CLIP
  if (ngClipped((ng_textureToWorld * vec4(g_dataPos, 1.0)).xyz))
  {
    alpha = 0.0;
#if NG_ACTIVITY && NG_CLIP_SIGNAL
    emission = vec3(0.0);
#endif
  }
#endif

#if NG_ACTIVITY
#if NG_VISIBILITY
  if (inFieldOfView)
  {
    alpha *= clamp(ngMax3(emission) / ng_emissionThreshold, ng_alphaMin, 1.0);
  }
#endif
  source = emission * ngStepMm;
#endif

  if (alpha > 0.0)
  {
    vec3 c = texture2D(in_colorTransferFunc_0[0], vec2(scalar.w, 0.0)).rgb;
#if NG_LAO
    // AL on the T1 grid; AE on its own box (of the T1's or a coarser grid), zero outside it.
    vec3 ambient = vec3(texture3D(ng_ambientLight, g_dataPos).r);
    vec3 aePos = g_dataPos * ng_ambientEmissionScale + ng_ambientEmissionOffset;
    if (all(greaterThanEqual(aePos, vec3(0.0))) && all(lessThanEqual(aePos, vec3(1.0))))
    {
      ambient += texture3D(ng_ambientEmission, aePos).rgb;
    }
    vec3 shade = ambient * c;
#else
    vec3 shade = ng_ambient * c;
#endif
#if NG_SHADE
    vec3 n = ngGradient(g_dataPos);
    float len = length(n);
    if (len > 1e-6)
    {
      float nDotL = abs(dot(n / len, ngViewDirection));
      shade += (ng_diffuse * nDotL + ng_specular * pow(nDotL, ng_specularPower)) * c;
    }
#endif
    source += alpha * shade;
  }
  g_fragColor.rgb += (1.0 - g_fragColor.a) * source;
  g_fragColor.a += (1.0 - g_fragColor.a) * alpha;
}
