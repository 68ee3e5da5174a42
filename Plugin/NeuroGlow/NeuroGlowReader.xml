<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="NeuroGlowReader" class="vtkNeuroGlowReader" label="NeuroGlow Reader">
      <Documentation short_help="Reads NIfTI-1 (.nii, .nii.gz) and a DICOM T1 at its RAS world position.">
        Reads 3D and 4D NIfTI-1 files with their orientation (sform/qform), scl_slope and
        scl_inter applied, and refuses truncated files. A 4D file gives one time step per
        volume at t = index x TR seconds. A DICOM T1 (a file of its series, .dcm, .ima or
        without extension, an enhanced multi-frame file, or a DICOMDIR listing one series) is
        read as the neuroglow command reads --t1, with its patient and series in the output's
        field data and in the information properties below.
      </Documentation>
      <StringVectorProperty name="FileNames" clean_command="RemoveAllFileNames"
        command="AddFileName" number_of_elements="1" repeat_command="1"
        panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The NIfTI file, or a list of 3D files read as a time series; or a file
          of a DICOM series (or several files of it, or its DICOMDIR), read as one T1.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="PatientName" command="GetPatientName" information_only="1">
        <Documentation>The DICOM T1's Patient's Name (empty for NIfTI).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="PatientID" command="GetPatientID" information_only="1">
        <Documentation>The DICOM T1's Patient ID (empty for NIfTI).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="SeriesDescription" command="GetSeriesDescription" information_only="1">
        <Documentation>The DICOM T1's Series Description (empty for NIfTI).</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="SeriesNumber" command="GetSeriesNumber" information_only="1">
        <SimpleIntInformationHelper/>
        <Documentation>The DICOM T1's Series Number (-1 for NIfTI or when absent).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="TimestepValues" repeatable="1" information_only="1">
        <TimeStepsInformationHelper/>
      </DoubleVectorProperty>
      <Hints>
        <ReaderFactory extensions="nii nii.gz" filename_patterns="*.nii;*.nii.gz"
          file_description="NeuroGlow NIfTI (oriented, RAS)"/>
        <ReaderFactory extensions="dcm DCM ima IMA" filename_patterns="DICOMDIR *"
          file_description="NeuroGlow DICOM T1 (a file of the series, or DICOMDIR)"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
