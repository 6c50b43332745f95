#include "preset_browser.h"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QListWidget>
#include <QPainter>
#include <QPushButton>
#include <QStandardPaths>
#include <QVBoxLayout>

namespace mg {

namespace {

QIcon placeholderIcon() {
    QPixmap pm(96, 96);
    pm.fill(QColor(40, 40, 46));
    QPainter p(&pm);
    p.setPen(QColor(120, 120, 130));
    p.drawRect(pm.rect().adjusted(0, 0, -1, -1));
    p.drawText(pm.rect(), Qt::AlignCenter, QStringLiteral("graph"));
    return QIcon(pm);
}

}  // namespace

QString PresetBrowser::builtinPresetDir() {
    const QString env = qEnvironmentVariable("MESOGRAPH_PRESETS");
    if (!env.isEmpty()) return env;
    const QDir exe(QCoreApplication::applicationDirPath());
    for (const char* rel : {"../../presets", "../share/mesograph/presets", "../presets"}) {
        const QString dir = QDir::cleanPath(exe.filePath(QString::fromLatin1(rel)));
        if (QFileInfo(dir).isDir()) return dir;
    }
    return {};
}

QString PresetBrowser::userPresetDir() {
    const QString dir =
        QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + QStringLiteral("/presets");
    QDir().mkpath(dir);
    return dir;
}

PresetBrowser::PresetBrowser(QWidget* parent) : QWidget(parent) {
    auto* v = new QVBoxLayout(this);
    v->setContentsMargins(4, 4, 4, 4);
    list_ = new QListWidget(this);
    list_->setViewMode(QListView::IconMode);
    list_->setIconSize(QSize(96, 96));
    list_->setGridSize(QSize(118, 128));
    list_->setResizeMode(QListView::Adjust);
    list_->setMovement(QListView::Static);
    list_->setWordWrap(true);
    v->addWidget(list_);
    auto* reload = new QPushButton(tr("Refresh"), this);
    v->addWidget(reload);
    connect(reload, &QPushButton::clicked, this, &PresetBrowser::refresh);
    connect(list_, &QListWidget::itemActivated, this, [this](QListWidgetItem* item) {
        emit presetActivated(item->data(Qt::UserRole).toString(),
                             item->data(Qt::UserRole + 1).toBool());
    });
    refresh();
}

void PresetBrowser::refresh() {
    list_->clear();
    const QIcon placeholder = placeholderIcon();
    auto addDir = [&](const QString& dir, bool user) {
        if (dir.isEmpty()) return;
        const QFileInfoList files =
            QDir(dir).entryInfoList({QStringLiteral("*.mgraph")}, QDir::Files, QDir::Name);
        for (const QFileInfo& f : files) {
            const QString png = f.absolutePath() + "/" + f.completeBaseName() + ".png";
            QIcon icon = QFileInfo::exists(png) ? QIcon(QPixmap(png)) : placeholder;
            auto* item = new QListWidgetItem(icon, f.completeBaseName(), list_);
            item->setData(Qt::UserRole, f.absoluteFilePath());
            item->setData(Qt::UserRole + 1, user);
            item->setToolTip(QStringLiteral("%1\n%2").arg(
                user ? tr("Your preset") : tr("Built-in preset"), f.absoluteFilePath()));
        }
    };
    addDir(builtinPresetDir(), false);
    addDir(userPresetDir(), true);
}

QStringList PresetBrowser::presetFiles() const {
    QStringList files;
    for (int i = 0; i < list_->count(); ++i) files << list_->item(i)->data(Qt::UserRole).toString();
    return files;
}

}  // namespace mg
