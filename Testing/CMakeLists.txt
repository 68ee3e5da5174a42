# End-to-end tests: the CLI against independent references (nibabel, numpy), the plugin in
# pvbatch and the real ParaView window under Xvfb. Each script prints "N passed, N failed".
set(python /usr/bin/python3) # Debian's python with numpy, scipy, nibabel
set(plugin_dir "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/paraview-5.11/plugins/NeuroGlow")
set(data "${NEUROGLOW_DATA_DIR}")

# The code's layout (.clang-format) and the 80-line limit on functions (docs/conventions.md).
add_test(NAME Conventions.SourcesFollowTheLayoutAndNoFunctionIsOver80Lines
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/check_conventions.sh ${PROJECT_SOURCE_DIR})

add_test(NAME CLI.BadInputGivesOneClearLineAndExitCode2
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/CLI/bad_input_test.sh $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.InfoAgreesWithNibabelOnRealFiles
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/info_vs_nibabel.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.T1FromObliqueAndEnhancedDicomHasDcm2niixGeometryAndVoxels
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/t1_dicom_test.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.SessionTakesTheEpiSeriesNotTheScannersOwnAndWarnsOfAnotherPatient
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/dicom_session_cli_test.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.SimulatedMotorRunFollowsTheParadigmInItsTruthOnly
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/simulate_truth_test.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.LaoAgreesWithAnIndependentNumpyImplementation
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/lao_vs_numpy.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.RenderDrawsTheGlowWhereTheActivationIs
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/render_cli_test.py
    $<TARGET_FILE:neuroglow> ${data})
set_tests_properties(CLI.RenderDrawsTheGlowWhereTheActivationIs PROPERTIES RESOURCE_LOCK xvfb)
add_test(NAME CLI.RenderWithBrainExtractionShowsTheGlowThatTheScalpHides
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh ${python}
    ${CMAKE_CURRENT_SOURCE_DIR}/CLI/render_brain_cli_test.py $<TARGET_FILE:neuroglow> ${data})
set_tests_properties(CLI.RenderWithBrainExtractionShowsTheGlowThatTheScalpHides PROPERTIES RESOURCE_LOCK xvfb)
add_test(NAME CLI.HeadlessSessionExtractsTheBrainOfItsT1AndExportsItsMask
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/session_brain_cli_test.py $<TARGET_FILE:neuroglow> ${data})
# The DICOM export in the T1's frame of reference against dcm2niix, and C-STORE to a real
# Orthanc on loopback (Debian's `orthanc`, started and stopped by the test); Xvfb for the 3D captures.
add_test(NAME CLI.DicomExportArrivesInOrthancInTheT1sFrameOfReferenceAndResendsAfterAnOutage
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh ${python}
    ${CMAKE_CURRENT_SOURCE_DIR}/CLI/dicom_export_test.py $<TARGET_FILE:neuroglow> ${data})
set_tests_properties(CLI.DicomExportArrivesInOrthancInTheT1sFrameOfReferenceAndResendsAfterAnOutage
  PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 300)
add_test(NAME CLI.MotionCorrectionAndCoregistrationRecoverTheSimulatedTruth
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/registration_cli_test.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.IntakeRecordsFolderAndIgtlInputInOrderBitForBit
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/intake_cli_test.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.HeadlessSessionRecordsEveryVolumeAndFindsTheActivation
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/session_cli_test.py $<TARGET_FILE:neuroglow> ${data})
# The session report (issue #20): HTML checked item by item, opened in chromium, and its PDF.
add_test(NAME CLI.SessionReportHoldsEveryItemOpensInABrowserAndPrintsToPdf
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/report_cli_test.py
    $<TARGET_FILE:neuroglow> $<TARGET_FILE:neuroglow-report-pdf> ${data})
set_tests_properties(CLI.SessionReportHoldsEveryItemOpensInABrowserAndPrintsToPdf PROPERTIES RESOURCE_LOCK xvfb
  ENVIRONMENT "NEUROGLOW_SCREENSHOTS=${CMAKE_BINARY_DIR}/Testing/Screenshots/report")
# Neurofeedback (issue #21): a UDP client here gets one value per acquisition that tracks the
# simulated activation, through a dropped volume, a spike and a head jump.
add_test(NAME CLI.FeedbackSendsOneValuePerVolumeThatTracksTheActivation
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/feedback_session_test.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.ActivityMapsFindTheSimulatedActivation
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/activity_cli_test.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.ActivityCensorsHighFdVolumesOutOfTheMap
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/activity_censor_test.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME CLI.MotionRegressorsKeepTheNoiseModelAndTheNullFalsePositiveRate
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/CLI/null_motion_nuisance_test.py $<TARGET_FILE:neuroglow> ${data})

# Reliability and security (issue #9; Testing/Reliability/RESULTS.md): a session killed at
# random moments leaves an intact recording; no process is started from the product's code.
add_test(NAME Reliability.KilledSessionLeavesAnIntactReplayableRecording
  COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/Reliability/kill_test.py $<TARGET_FILE:neuroglow> ${data})
add_test(NAME Reliability.NoShellCommandIsBuiltAnywhere
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/Reliability/no_shell_test.sh ${PROJECT_SOURCE_DIR})
# The libFuzzer targets (their own clang build in BUILD/fuzz): the kept findings replayed, then
# a short run of each with a fixed seed (the CI's short form); long runs and their committed
# results: Testing/Fuzz/fuzz.sh SECONDS, Testing/Reliability/RESULTS.md.
add_test(NAME Reliability.FuzzTargetsFindNothingInAShortRunOfEach
  COMMAND ${CMAKE_COMMAND} -E env FUZZ_SEED=1 NEUROGLOW_DATA=${data}
    bash ${CMAKE_CURRENT_SOURCE_DIR}/Fuzz/fuzz.sh 10 ${CMAKE_BINARY_DIR}/fuzz ${CMAKE_BINARY_DIR}/fuzz/fuzz-summary.txt)
# The fast Logic test programs under ASan + UBSan (a build of their own in BUILD/sanitizers):
# the CI's short form. The parsers are also fuzzed under both; the full pass (every Logic
# test program, ~25 min here) is Testing/Reliability/sanitizers.sh, results in RESULTS.md.
add_test(NAME Reliability.LogicTestsRunCleanUnderAddressAndUndefinedBehaviourSanitizers
  COMMAND ${CMAKE_COMMAND} -E env NEUROGLOW_DATA=${data}
    "SANITIZE_PROGRAMS=NeuroGlowCoreTests NeuroGlowActivityTests NeuroGlowIlluminationTests NeuroGlowLightingTests NeuroGlowIntakeTests"
    bash ${CMAKE_CURRENT_SOURCE_DIR}/Reliability/sanitizers.sh ${CMAKE_BINARY_DIR}/sanitizers ${CMAKE_BINARY_DIR}/sanitizers)
# Both build with -j2 of their own: alone, so that the timed and GUI tests are not starved.
set_tests_properties(Reliability.FuzzTargetsFindNothingInAShortRunOfEach
  Reliability.LogicTestsRunCleanUnderAddressAndUndefinedBehaviourSanitizers PROPERTIES TIMEOUT 3600 RUN_SERIAL TRUE)

if(NEUROGLOW_BUILD_PLUGIN)
  add_test(NAME Plugin.PvbatchReaderMatchesInfo
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh pvbatch ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/reader_test.py
      ${plugin_dir}/NeuroGlow.so $<TARGET_FILE:neuroglow> ${data})
  add_test(NAME Plugin.PvbatchReaderReadsADicomT1AtDcm2niixsPositionWithItsPatient
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh pvbatch ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/dicom_t1_reader_test.py
      ${plugin_dir}/NeuroGlow.so ${data})
  add_test(NAME Plugin.PvbatchSessionReplayFindsTheActivationAndRecordsEverything
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh pvbatch ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/session_source_test.py
      ${plugin_dir}/NeuroGlow.so $<TARGET_FILE:neuroglow> ${data})
  add_test(NAME Plugin.SessionWithAScalpedT1ShowsTheGlowInItsExtractedBrain
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh pvbatch ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/session_brain_view_test.py
      ${plugin_dir}/NeuroGlow.so $<TARGET_FILE:neuroglow> ${data} ${PROJECT_SOURCE_DIR}
      ${CMAKE_BINARY_DIR}/Testing/Screenshots/session_brain)
  add_test(NAME Plugin.GlowRepresentationLightsThePrecentralGyri
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh pvbatch ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/glow_representation_test.py
      ${plugin_dir}/NeuroGlow.so $<TARGET_FILE:neuroglow> ${data} ${PROJECT_SOURCE_DIR}
      ${CMAKE_BINARY_DIR}/Testing/Screenshots/representation)
  add_test(NAME Plugin.GuiWindowShowsDockPanelAndScene
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/gui_smoke_test.sh
      ${plugin_dir} ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/neuroglow_scene.py ${data}
      ${CMAKE_BINARY_DIR}/Testing/Screenshots)
  add_test(NAME Plugin.GuiPanelRunsSessionsWithTheSubjectDisplayAndSurvivesASourceFault
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/session_gui_test.sh
      ${plugin_dir} $<TARGET_FILE:neuroglow> ${data} ${CMAKE_BINARY_DIR}/Testing/Screenshots/session)
  # Client-server (issue #23): a pvserver on loopback, one process or two under MPI, each with
  # an Xvfb of its own; the client pvpython, then the real ParaView window.
  add_test(NAME Plugin.PvserverRunsTheSessionAndDrawsTheGlowForAPvpythonClient
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/client_server_test.sh 1 pvpython
      ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/client_server_test.py ${plugin_dir}/NeuroGlow.so $<TARGET_FILE:neuroglow>
      ${data} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/Testing/Screenshots/client_server)
  add_test(NAME Plugin.MpiPvserverOfTwoProcessesDrawsTheGlowAndRefusesASplitT1
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/client_server_test.sh 2 pvpython
      ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/client_server_test.py ${plugin_dir}/NeuroGlow.so $<TARGET_FILE:neuroglow>
      ${data} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/Testing/Screenshots/client_server)
  add_test(NAME Plugin.GuiPanelConnectedToAPvserverDrivesASessionThere
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/Plugin/client_server_gui_test.sh
      ${plugin_dir} $<TARGET_FILE:neuroglow> ${data} ${CMAKE_BINARY_DIR}/Testing/Screenshots/client_server)
  set_tests_properties(Plugin.PvserverRunsTheSessionAndDrawsTheGlowForAPvpythonClient
    Plugin.MpiPvserverOfTwoProcessesDrawsTheGlowAndRefusesASplitT1 PROPERTIES TIMEOUT 600)
  # The window's session must keep up while the server draws on the same two cores: alone.
  set_tests_properties(Plugin.GuiPanelConnectedToAPvserverDrivesASessionThere PROPERTIES RUN_SERIAL ON TIMEOUT 600)
  add_test(NAME Plugin.HeadlessDemoRendersColin27
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/with-xvfb.sh pvbatch
      ${CMAKE_CURRENT_SOURCE_DIR}/Scripts/neuroglow_scene.py --png ${CMAKE_BINARY_DIR}/Testing/Screenshots/demo.png)
  set_tests_properties(Plugin.HeadlessDemoRendersColin27 PROPERTIES
    ENVIRONMENT "NEUROGLOW_PLUGIN=${plugin_dir}/NeuroGlow.so;NEUROGLOW_DATA=${data};NEUROGLOW_CLI=$<TARGET_FILE:neuroglow>"
    PASS_REGULAR_EXPRESSION "glowing with a simulated motor activation\nneuroglow_scene: rendered to .*demo.png")
  set_tests_properties(Plugin.GuiWindowShowsDockPanelAndScene PROPERTIES
    ENVIRONMENT "NEUROGLOW_CLI=$<TARGET_FILE:neuroglow>")
  # Each has an Xvfb of its own (with-xvfb.sh), but llvmpipe takes both cores: one at a time.
  set_tests_properties(Plugin.PvbatchReaderMatchesInfo Plugin.PvbatchReaderReadsADicomT1AtDcm2niixsPositionWithItsPatient
    Plugin.PvbatchSessionReplayFindsTheActivationAndRecordsEverything
    Plugin.SessionWithAScalpedT1ShowsTheGlowInItsExtractedBrain
    Plugin.GlowRepresentationLightsThePrecentralGyri
    Plugin.GuiWindowShowsDockPanelAndScene Plugin.GuiPanelRunsSessionsWithTheSubjectDisplayAndSurvivesASourceFault
    Plugin.HeadlessDemoRendersColin27 Plugin.PvserverRunsTheSessionAndDrawsTheGlowForAPvpythonClient
    Plugin.MpiPvserverOfTwoProcessesDrawsTheGlowAndRefusesASplitT1 PROPERTIES RESOURCE_LOCK xvfb)
  set_tests_properties(Plugin.GuiWindowShowsDockPanelAndScene PROPERTIES TIMEOUT 400)
  # Its screenshots must catch the glow while the cue is on: drawn from the GUI thread between
  # the played events, slowed by a second render-heavy test beside it; so it runs alone.
  set_tests_properties(Plugin.GuiPanelRunsSessionsWithTheSubjectDisplayAndSurvivesASourceFault PROPERTIES RUN_SERIAL ON TIMEOUT 900)
  # The Debian package, built in a folder of its own (beside this build, as deep, so that ccache
  # gives it this build's objects) and installed for real: nothing else may run meanwhile (an
  # installed plugin would load in the other tests' ParaView too).
  add_test(NAME Package.DebianPackageInstallsTheCliAndAPluginParaViewLoads
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/Package/debian_package_test.sh ${CMAKE_BINARY_DIR}-package ${data})
  set_tests_properties(Package.DebianPackageInstallsTheCliAndAPluginParaViewLoads PROPERTIES RUN_SERIAL ON TIMEOUT 2400)
endif()
