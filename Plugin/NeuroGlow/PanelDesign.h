#pragma once
// The events file the operator picks, as the Real-time fMRI panel plots it: read through
// Logic (DesignFiles: BIDS events.tsv, BrainVoyager .prt) and weighed by the contrast as the
// session will (SessionOptions), then handed to the Qt-only panel as its plain DesignView
// (Widgets read no file format). Glue between Logic and Widgets, no ParaView.

#include "SessionPanel.h"

namespace neuroglow
{

/// The design of `eventsFile` with `contrast`'s weights ("": every condition +1), each event
/// (onset, duration) in s from the run's first acquisition; or the InputError's one line
/// (file:line for a row that does not parse, the known conditions for an unknown contrast).
/// `trS` converts a .prt in Volumes (0: no TR known yet; such a file is refused, as the
/// session refuses it).
DesignReading ReadPanelDesign(const QString& eventsFile, const QString& contrast, double trS);

} // namespace neuroglow
