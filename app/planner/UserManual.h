#pragma once
// Help > User manual: docs/gui.md, built into the binary (app/planner/manual.qrc, so an
// installed planner has it too) and shown as rich text. Its screenshots come with it; links
// to the other documents (docs/*.md) are not bundled and only say where to find them.
#include <QString>

class QWidget;

namespace vrcm {

// The manual's Markdown text ("" if the resource is missing).
QString userManualMarkdown();
// A new read-only browser showing the manual (objectName "userManualText").
QWidget* makeUserManualView();

}  // namespace vrcm
