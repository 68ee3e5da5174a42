<?xml version="1.0" ?>
<!-- ParaView Qt test: the NeuroGlow dock window is in the main window with its panel. -->
<pqevents>
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow" property="windowTitle" arguments="Real-time fMRI" />
  <pqcheck object="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel/StatusLabel" property="text" arguments="No session running" />
</pqevents>
