<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="NeuroGlowReader" class="vtkNeuroGlowReader" label="NeuroGlow Reader">
      <Documentation short_help="Reads NIfTI-1 (.nii, .nii.gz) at its RAS world position.">
        Reads 3D and 4D NIfTI-1 files with their orientation (sform/qform), scl_slope and
        scl_inter applied, and refuses truncated files. A 4D file gives one time step per
        volume at t = index x TR seconds.
      </Documentation>
      <StringVectorProperty name="FileNames" clean_command="RemoveAllFileNames"
        command="AddFileName" number_of_elements="1" repeat_command="1"
        panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The NIfTI file, or a list of 3D files read as a time series.</Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="TimestepValues" repeatable="1" information_only="1">
        <TimeStepsInformationHelper/>
      </DoubleVectorProperty>
      <Hints>
        <ReaderFactory extensions="nii nii.gz" filename_patterns="*.nii;*.nii.gz"
          file_description="NeuroGlow NIfTI (oriented, RAS)"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
