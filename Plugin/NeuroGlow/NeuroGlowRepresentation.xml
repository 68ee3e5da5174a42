<ServerManagerConfiguration>
  <ProxyGroup name="representations">
    <RepresentationProxy name="NeuroGlowVolumeRepresentation" class="vtkNeuroGlowVolumeRepresentation"
      processes="client|renderserver|dataserver"
      base_proxygroup="representations" base_proxyname="UniformGridVolumeRepresentation">
      <Documentation short_help="The T1 lit with local ambient occlusion, glowing where the activity map is active.">
        ParaView's volume representation with NeuroGlow's glow mapper: the T1 (colour and
        opacity from the usual editor) shaded with local ambient occlusion (AL, recomputed in
        the background when the opacity changes), the activity map's emission (cE) and the
        glow's own ambient emission (AE) lighting the tissue around it. A live session's map
        brings the session's lighting; any other map is lit on a thread of this
        representation's own. Builtin sessions only.
      </Documentation>
      <InputProperty name="Activity" command="SetInputConnection" port_index="1">
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <Documentation>The activity map (fMRI grid, one scalar per voxel) that glows.</Documentation>
      </InputProperty>
      <DoubleVectorProperty name="FmriToT1Matrix" label="fMRI to T1 Matrix" command="SetFmriToT1Matrix"
        number_of_elements="16" argument_is_array="1"
        default_values="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1">
        <Documentation>Maps fMRI world to T1 world (RAS mm), 16 numbers row by row.</Documentation>
      </DoubleVectorProperty>
      <ProxyProperty name="EmissionLookupTable" command="SetEmissionLookupTable">
        <ProxyGroupDomain name="groups">
          <Group name="lookup_tables"/>
        </ProxyGroupDomain>
        <Documentation>Emission transfer function: cE = colour x opacity (per mm) of the activity.</Documentation>
      </ProxyProperty>
      <IntVectorProperty name="AmbientOcclusion" label="Local Ambient Occlusion" command="SetAmbientOcclusion"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Shade with local ambient occlusion (off: the constant ambient).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="AmbientEmission" label="Glow Lights the Tissue" command="SetAmbientEmission"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>The glow's own ambient light (AE); off is the paper's faster mode.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="GlowOnlyInTissue" label="Glow Only In Tissue" command="SetGlowOnlyInTissue"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>The glow only where the T1's transfer function shows tissue (opacity above 0); off: wherever the map glows.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="VisibilityEnhancement" command="SetVisibilityEnhancement"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Inside the fMRI field of view, alpha' = alpha clamp(e / threshold, alpha_min, 1).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="AlphaMin" label="Alpha Min" command="SetAlphaMin"
        number_of_elements="1" default_values="0.02">
        <DoubleRangeDomain name="range" min="0" max="1"/>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="EmissionThreshold" command="SetEmissionThreshold"
        number_of_elements="1" default_values="0.2">
        <DoubleRangeDomain name="range" min="0.001" max="10"/>
        <Documentation>Visibility enhancement's e_thr: emission per mm (brightest channel).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="LaoRays" label="LAO Rays" command="SetLaoRays" number_of_elements="1" default_values="32">
        <IntRangeDomain name="range" min="1" max="512"/>
      </IntVectorProperty>
      <DoubleVectorProperty name="LaoRadiusMm" label="LAO Radius (mm)" command="SetLaoRadiusMm"
        number_of_elements="1" default_values="16">
        <DoubleRangeDomain name="range" min="1" max="64"/>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="LaoOffsetMm" label="LAO Offset (mm)" command="SetLaoOffsetMm"
        number_of_elements="1" default_values="0.4" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="8"/>
      </DoubleVectorProperty>
      <IntVectorProperty name="LaoSteps" label="LAO Steps" command="SetLaoSteps" number_of_elements="1"
        default_values="31" panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="256"/>
      </IntVectorProperty>
      <IntVectorProperty name="LaoEmissionGrid" label="Glow Grid Factor" command="SetLaoEmissionGrid"
        number_of_elements="1" default_values="2" panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="4"/>
      </IntVectorProperty>
      <IntVectorProperty name="GlowClip" label="Clip" command="SetGlowClip" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
      </IntVectorProperty>
      <DoubleVectorProperty name="GlowClipPlane" label="Clip Plane (n, d)" command="SetGlowClipPlane"
        number_of_elements="4" default_values="0 0 -1 0">
        <Documentation>Keeps the points x (RAS mm) with n.x >= d.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="ClipSignal" label="Clip the Glow Too" command="SetClipSignal"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
      </IntVectorProperty>
      <IntVectorProperty name="AmbientLightComputations" command="GetAmbientLightComputations"
        information_only="1" panel_visibility="never">
        <SimpleIntInformationHelper/>
        <Documentation>How many times the lighting drawn has had its AL computed (an opacity edit recomputes it).</Documentation>
      </IntVectorProperty>
      <Property name="WaitForLighting" command="WaitForLighting" panel_visibility="never">
        <Documentation>Waits until the representation's own lighting (without a live session) is
          computed, so that the next render shows it (scripts: InvokeCommand).</Documentation>
      </Property>
    </RepresentationProxy>

    <Extension name="UniformGridRepresentation">
      <RepresentationType subproxy="NeuroGlowVolumeRepresentation" text="NeuroGlow Volume"/>
      <SubProxy>
        <Proxy name="NeuroGlowVolumeRepresentation" proxygroup="representations"
          proxyname="NeuroGlowVolumeRepresentation"/>
        <ShareProperties subproxy="VolumeRepresentation">
          <Exception name="Input"/>
          <Exception name="Visibility"/>
          <Exception name="Representation"/>
        </ShareProperties>
        <ExposedProperties>
          <PropertyGroup label="NeuroGlow">
            <Property name="Activity"/>
            <Property name="FmriToT1Matrix"/>
            <Property name="EmissionLookupTable"/>
            <Property name="AmbientOcclusion"/>
            <Property name="AmbientEmission"/>
            <Property name="GlowOnlyInTissue"/>
            <Property name="VisibilityEnhancement"/>
            <Property name="AlphaMin"/>
            <Property name="EmissionThreshold"/>
            <Property name="LaoRays"/>
            <Property name="LaoRadiusMm"/>
            <Property name="LaoOffsetMm"/>
            <Property name="LaoSteps"/>
            <Property name="LaoEmissionGrid"/>
            <Property name="GlowClip"/>
            <Property name="GlowClipPlane"/>
            <Property name="ClipSignal"/>
          </PropertyGroup>
          <Property name="AmbientLightComputations"/>
          <Property name="WaitForLighting"/>
        </ExposedProperties>
      </SubProxy>
    </Extension>
  </ProxyGroup>
</ServerManagerConfiguration>
