#include "app/planner/UserManual.h"

#include <QCursor>
#include <QFile>
#include <QTextBlock>
#include <QTextBrowser>
#include <QTextCursor>
#include <QTextDocument>
#include <QToolTip>
#include <QUrl>

// Q_INIT_RESOURCE must be used outside a namespace: the resource lives in a static library,
// whose registration the linker would otherwise drop.
static void initManualResource() { Q_INIT_RESOURCE(manual); }

namespace vrcm {

namespace {
const char* kManualPath = ":/vrcm/manual/gui.md";
constexpr int kImageWidthPx = 720;  // the window is 820 px wide (MainWindow's Help menu)
}

QString userManualMarkdown() {
    initManualResource();
    QFile f(kManualPath);
    if (!f.open(QIODevice::ReadOnly)) return {};
    return QString::fromUtf8(f.readAll());
}

QWidget* makeUserManualView() {
    auto* browser = new QTextBrowser;
    browser->setObjectName("userManualText");
    // Relative image paths (the screenshots) resolve in the resource folder.
    browser->setSearchPaths({":/vrcm/manual"});
    browser->setOpenLinks(false);
    const QString markdown = userManualMarkdown();
    if (markdown.isEmpty())
        browser->setPlainText("The user manual is missing from this build (docs/gui.md).");
    else
        browser->setMarkdown(markdown);
    // The screenshots (1216 px wide) at the window's width, not beyond it.
    QTextDocument* doc = browser->document();
    for (QTextBlock b = doc->begin(); b.isValid(); b = b.next())
        for (QTextBlock::iterator it = b.begin(); !it.atEnd(); ++it) {
            const QTextFragment f = it.fragment();
            if (!f.charFormat().isImageFormat()) continue;
            QTextImageFormat image = f.charFormat().toImageFormat();
            image.setWidth(kImageWidthPx);
            QTextCursor c(doc);
            c.setPosition(f.position());
            c.setPosition(f.position() + f.length(), QTextCursor::KeepAnchor);
            c.setCharFormat(image);
        }
    QObject::connect(browser, &QTextBrowser::anchorClicked, browser, [browser](const QUrl& url) {
        if (url.scheme().isEmpty() && url.path().isEmpty() && url.hasFragment()) {
            browser->scrollToAnchor(url.fragment());
            return;
        }
        // The other documents are not built in: say where they are.
        QToolTip::showText(
            QCursor::pos(),
            QString("%1 is in the project's docs folder (not built into the planner).")
                .arg(url.toString()),
            browser);
    });
    return browser;
}

}  // namespace vrcm
