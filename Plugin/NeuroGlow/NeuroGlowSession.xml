<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="NeuroGlowSession" class="vtkNeuroGlowSession" label="NeuroGlow Session">
      <Documentation short_help="A live real-time fMRI session: record, motion-correct, CCA, glow.">
        Runs NeuroGlow's live pipeline on a source (replay:FILE, folder:DIR or igtl://HOST:PORT):
        every volume is recorded to the output folder first, motion-corrected, windowed, and
        the activity map computed and lit. Output 0 is the activity map as shown (the glow
        level, 0 where it does not pass the threshold), output 1 the motion table, output 2 the status, output 3 the T1 as shown (the brain alone with BrainExtraction), output 4 the slice mosaic. Set
        Running to start; unset it to stop and write the exports.
      </Documentation>
      <StringVectorProperty name="Source" command="SetSource" number_of_elements="1" default_values="igtl://127.0.0.1:18944">
        <Documentation>replay:FILE.nii.gz[?speed=N], folder:DIR or igtl://HOST:PORT.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="T1FileName" command="SetT1FileName" number_of_elements="1">
        <FileListDomain name="files"/>
        <Documentation>The subject's T1 (NIfTI).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="OutputFolder" command="SetOutputFolder" number_of_elements="1">
        <Documentation>Session folder to create (or, with Resume, to continue): recording/, timings.jsonl, the exports.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="EventsFile" command="SetEventsFile" number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Documentation>The task design: a BIDS events.tsv or a BrainVoyager .prt (in msec, or in
          volumes when the source gives the TR first). Empty: blocks of Period.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="Contrast" command="SetContrast" number_of_elements="1" default_values="">
        <Documentation>Conditions weighed, e.g. finger-foot; empty: every condition against the baseline.</Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="Period" command="SetPeriod" number_of_elements="1" default_values="40">
        <DoubleRangeDomain name="range" min="1"/>
        <Documentation>Task + rest period, seconds.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Window" command="SetWindow" number_of_elements="1" default_values="80">
        <DoubleRangeDomain name="range" min="1"/>
        <Documentation>Sliding window, seconds.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Method" command="SetMethod" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="CCA"/>
          <Entry value="1" text="GLM"/>
        </EnumerationDomain>
        <Documentation>Restricted CCA with the five spatial filters, or the GLM baseline.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="TaskFirst" command="SetTaskFirst" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>The run starts with a task block.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="RunStart" command="SetRunStart" number_of_elements="1" default_values="-1">
        <Documentation>Acquisition number of the run's first volume, whether it came or not: the
          paradigm's clock starts there, so a late start keeps its phase (-1: the source's numbering,
          DICOM 1, otherwise 0).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="TriggerOffset" command="SetTriggerOffset" number_of_elements="1" default_values="0">
        <Documentation>Seconds from the paradigm's start to the run's first acquisition.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Fdr" command="SetFdr" number_of_elements="1" default_values="0.05">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>The glow shows task activation significant at this false-discovery rate q
          (Benjamini-Hochberg over the brain), graded by the statistic (0: not by FDR).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CensorFd" command="SetCensorFd" number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Volumes whose framewise displacement is above this (mm) are recorded and
          corrected but left out of the window and the whole-run map (0: none).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="MotionRegressors" command="SetMotionRegressors" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Regress each volume's 6 realignment parameters out of the statistic (the residue of
          head motion that correction leaves); they cost their rank in degrees of freedom.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MotionDerivatives" command="SetMotionDerivatives" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Also their change per volume (12 regressors in all).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="PolynomialDrift" command="SetPolynomialDrift" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Regress slow drift beyond the linear: a polynomial of the run's time of degree
          1 + window / 150 s (the 80 s window keeps the linear alone), and 3 for the whole-run map.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="PBelow" command="SetPBelow" number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Instead: where the uncorrected p is at most this (0: not by p).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ShowAbove" command="SetShowAbove" number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Instead: where the statistic reaches this, rho for CCA, t for GLM (with Fdr
          and PBelow 0 and this 0: rho 0.9, t 5).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Illumination" command="SetIllumination" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Compute the T1's ambient light and the activity's glow.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="BrainExtraction" command="SetBrainExtraction" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Show and light the brain alone: extracted from the T1 before the live phase (affine
          registration to the Colin27 template, its brain mask refined on the T1), so that the scalp does not
          hide the glow; output 3 is that T1 and brain_mask.nii.gz is exported. Off: the whole T1.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="BrainTemplate" command="SetBrainTemplate" number_of_elements="1" default_values="">
        <Documentation>Folder with the template ch2.nii.gz and ch2bet.nii.gz; empty: $NEUROGLOW_BRAIN_TEMPLATE,
          else /usr/share/mricron/templates (Debian's mricron-data). Without it the whole T1 is shown.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="FeedbackRegion" command="SetFeedbackRegion" number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Documentation>Neurofeedback's target region: a mask (.nii.gz; on the fMRI grid it is taken in fMRI
          world, else in T1 world) or aal:LABEL (an AAL region through the T1's registration to Colin27).
          Empty: no feedback. One value per acquisition is recorded (feedback.jsonl) and sent.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="FeedbackReference" command="SetFeedbackReference" number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Documentation>A reference region (a mask or aal:LABEL) for FeedbackKind 2, target minus reference.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="FeedbackDestination" command="SetFeedbackDestination" number_of_elements="1" default_values="">
        <Documentation>Where the values go: udp://127.0.0.1:PORT or tcp://127.0.0.1:PORT (another address only
          when named in ?allow=); empty: recorded and shown only.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="FeedbackKind" command="SetFeedbackKind" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="percent signal change"/>
          <Entry value="1" text="the map's mean in the region"/>
          <Entry value="2" text="target minus reference"/>
        </EnumerationDomain>
        <Documentation>The feedback value; percent signal change is against the most recent rest block.</Documentation>
      </IntVectorProperty>
      <Property name="PulseTrigger" command="PulseTrigger" panel_visibility="never">
        <Documentation>A scanner trigger pulse now: the running session's timings count from it.</Documentation>
      </Property>
      <IntVectorProperty name="Resume" command="SetResume" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Continue the session recorded in OutputFolder (after a crash): its recorded volumes refill the window first, then the source goes on; a volume recorded already is not taken twice.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Running" command="SetRunning" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Start (on) or stop (off: the exports are written) the session.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="RunningInfo" command="GetRunning" information_only="1" panel_visibility="never">
        <SimpleIntInformationHelper/>
        <Documentation>1 while the session runs (on the server: a client reads it here).</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="LastError" command="GetLastError" information_only="1" panel_visibility="never">
        <SimpleStringInformationHelper/>
        <Documentation>Why the last start failed, or empty.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="SnapshotVersion" command="GetSnapshotVersion" information_only="1" panel_visibility="never">
        <SimpleIntInformationHelper/>
        <Documentation>Counts the status snapshots taken in: a client updates and fetches the outputs when it changes.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Cue" command="GetCue" information_only="1" panel_visibility="never">
        <SimpleIntInformationHelper/>
        <Documentation>The subject's cue now on the acquisition clock: 0 none, 1 task, 2 rest.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="FollowMosaicPixel" command="FollowMosaicPixel" number_of_elements="2"
        default_values="-1 -1" panel_visibility="never">
        <Documentation>The time course follows the voxel the slice mosaic (output 4) shows at this pixel (x, y, rows
          from the top); between the slices, the map's most active voxel.</Documentation>
      </IntVectorProperty>
      <Property name="FollowPeak" command="FollowPeak" panel_visibility="never">
        <Documentation>The time course follows the map's most active voxel again.</Documentation>
      </Property>
      <OutputPort name="Activity" index="0"/>
      <OutputPort name="Motion" index="1"/>
      <OutputPort name="Status" index="2"/>
      <OutputPort name="T1" index="3"/>
      <OutputPort name="Mosaic" index="4"/>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
