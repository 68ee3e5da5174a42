<?xml version="1.0" ?>
<!-- ParaView Qt test of the live demo as scripts/demo.sh opens it (gui_smoke_test.sh fills in
     @LIVE_FOLDER@, the scene's NEUROGLOW_LIVE_FOLDER, and @DATA@). It plays once the scene has
     started its session: the panel must follow that session with its settings, and ParaView's
     "Output Messages" window (outputWidgetDock, opened by the first warning) must stay closed.
     A pause blocks the GUI; the panel's timer runs between the played events. -->
<pqevents>
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/SourceEdit" property="text" arguments="replay:@LIVE_FOLDER@/sim/run.nii.gz?speed=4" />
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/T1EditRow/T1Edit" property="text" arguments="@DATA@/ch2bet.nii.gz" />
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/OutputEditRow/OutputEdit" property="text" arguments="@LIVE_FOLDER@/session" />
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/PeriodBox" property="value" arguments="40" />
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/WindowBox" property="value" arguments="80" />
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/StartButton" property="text" arguments="Stop" />
  <!-- 24 s and more (each event also draws): the co-registration, then the 80 s window fills
       at 4x (20 s) and the first maps glow. -->
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/StatusLabel" property="text" arguments="Session live" />
  <pqcheck object="pqClientMainWindow/outputWidgetDock" property="visible" arguments="false" />
  <!-- The panel stops the session the script started; the exports raise no warning either. -->
  <pqevent object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/StartButton" command="activate" arguments="" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="2000" />
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/StatusLabel" property="text" arguments="Session stopped" />
  <pqcheck object="pqClientMainWindow/outputWidgetDock" property="visible" arguments="false" />
</pqevents>
