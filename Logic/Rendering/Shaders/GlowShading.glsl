// NeuroGlow: one sample of the glow ray caster (replaces VTK's shading block; never write
// VTK's tag names in these comments: VTK would replace them here too).
// Source at a sample (method.md): g = A + kd (L.N) c + ks (N.H)^p c, A = (AL + AE) c + cE.
// The T1's terms scatter light, so they are weighted by the step's opacity alpha (VTK's
// table is already corrected for the step length); the emission cE (per mm) is a source of
// its own and adds cE * step(mm), occluded only by what lies in front of it.
// Visibility enhancement inside the fMRI field of view: alpha *= clamp(e / e_thr, alpha_min, 1),
// e = the brightest channel of cE. Headlight: L = V = H = minus the ray direction.
if (!g_skip)
{
  vec4 scalar = texture3D(in_volume[0], g_dataPos);
  scalar.r = scalar.r * in_volume_scale[0].r + in_volume_bias[0].r;
  scalar = vec4(scalar.r);
  float alpha = computeOpacity(scalar);
  vec3 stepMm = g_dirStep * ng_textureExtentMm;

  vec3 emission = vec3(0.0);
  bool inFieldOfView = false;
  if (ng_haveActivity == 1)
  {
    vec3 a = (ng_textureToActivity * vec4(g_dataPos, 1.0)).xyz;
    inFieldOfView = all(greaterThanEqual(a, ng_activityTexMin)) && all(lessThanEqual(a, ng_activityTexMax));
    if (inFieldOfView)
    {
      float e = texture3D(ng_activity, a).r;
      emission = texture2D(ng_emissionTable, vec2(e * ng_emissionScaleBias.x + ng_emissionScaleBias.y, 0.5)).rgb;
    }
  }

  if (ng_clipPlaneCount > 0 && ngClipped((ng_textureToWorld * vec4(g_dataPos, 1.0)).xyz))
  {
    alpha = 0.0;
    if (ng_clipSignal == 1)
    {
      emission = vec3(0.0);
    }
  }
  if (ng_useVisibility == 1 && inFieldOfView)
  {
    alpha *= clamp(ngMax3(emission) / ng_emissionThreshold, ng_alphaMin, 1.0);
  }

  vec3 source = emission * length(stepMm);
  if (alpha > 0.0)
  {
    vec3 c = texture2D(in_colorTransferFunc_0[0], vec2(scalar.w, 0.0)).rgb;
    vec3 shade;
    if (ng_useLao == 1)
    {
      vec4 light = texture3D(ng_lightEmission, g_dataPos); // rgb = AE, a = AL
      shade = (light.a + float(ng_useAe) * light.rgb) * c;
    }
    else
    {
      shade = ng_ambient * c;
    }
    if (ng_shade == 1)
    {
      vec3 n = ngGradient(g_dataPos);
      float len = length(n);
      if (len > 1e-6)
      {
        float nDotL = abs(dot(n / len, normalize(stepMm)));
        shade += (ng_diffuse * nDotL + ng_specular * pow(nDotL, ng_specularPower)) * c;
      }
    }
    source += alpha * shade;
  }
  g_fragColor.rgb += (1.0 - g_fragColor.a) * source;
  g_fragColor.a += (1.0 - g_fragColor.a) * alpha;
}
