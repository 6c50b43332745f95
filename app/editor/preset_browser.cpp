#include "preset_browser.h"

#include <QCoreApplication>
#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QListWidget>
#include <QPainter>
#include <QPushButton>
#include <QStandardPaths>
#include <QThread>
#include <QVBoxLayout>

#include "data_preview.h"
#include "graph/atomic_file.h"
#include "graph/evaluator.h"
#include "graph/graph_file.h"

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

constexpr int kThumbnailWorkingSize = 128;

// The preset's first output that has a picture, small; null if none evaluates.
QImage renderThumbnail(const QString& file, const NodeRegistry& registry,
                       const CancelToken& cancel) {
    try {
        Graph g = loadGraph(file.toStdString(), registry);
        g.settings().workingSize = kThumbnailWorkingSize;
        ValueCache cache(size_t(512) << 20);
        Evaluator evaluator(g, cache, cancel);
        for (const PortRef& out : g.outputs()) {
            if (cancel.isCancelled()) return {};
            try {
                const QImage image = thumbnailOf(evaluator.evaluate(out), 96);
                if (!image.isNull()) return image;
            } catch (const std::exception&) {
                // This output failed (a missing input file, say): try the next.
            }
        }
    } catch (const std::exception&) {
        // Not loadable with these node types: it keeps the placeholder.
    }
    return {};
}

}  // namespace

QString PresetBrowser::thumbnailCacheDir() {
    const QString dir = QStandardPaths::writableLocation(QStandardPaths::CacheLocation) +
                        QStringLiteral("/preset-thumbnails");
    QDir().mkpath(dir);
    return dir;
}

QString PresetBrowser::cachedThumbnailPath(const QString& presetFile) {
    QFile f(presetFile);
    if (!f.open(QIODevice::ReadOnly)) return {};
    QCryptographicHash hash(QCryptographicHash::Sha1);
    hash.addData(f.readAll());
    hash.addData(QByteArray("/thumbnail-v1/") + QByteArray::number(kThumbnailWorkingSize));
    return thumbnailCacheDir() + "/" + QString::fromLatin1(hash.result().toHex()) + ".png";
}

PresetBrowser::~PresetBrowser() {
    cancel_.cancel();
    if (worker_) worker_->wait();  // shutdown only; the evaluation polls the token
}

void PresetBrowser::setRegistry(const NodeRegistry* registry) {
    registry_ = registry;
    refresh();
}

void PresetBrowser::renderMissing(const QStringList& files) {
    if (files.isEmpty() || !registry_ || worker_) return;
    const NodeRegistry* registry = registry_;
    const CancelToken cancel = cancel_;
    worker_ = QThread::create([this, files, registry, cancel] {
        for (const QString& file : files) {
            if (cancel.isCancelled()) return;
            const QString target = cachedThumbnailPath(file);
            if (target.isEmpty() || QFileInfo::exists(target)) continue;
            const QImage image = renderThumbnail(file, *registry, cancel);
            if (image.isNull()) continue;
            try {
                writeViaTempFile(target.toStdString(), [&](const std::filesystem::path& tmp) {
                    if (!image.save(QString::fromStdString(tmp.string()), "PNG"))
                        throw Error("cannot write " + tmp.string());
                });
            } catch (const std::exception&) {
                continue;
            }
            QMetaObject::invokeMethod(this, [this, file] { emit thumbnailRendered(file); },
                                      Qt::QueuedConnection);
        }
    });
    worker_->setParent(this);
    connect(worker_, &QThread::finished, this, [this] {
        worker_->deleteLater();
        worker_ = nullptr;
        emit thumbnailsDone();
    });
    worker_->start(QThread::LowestPriority);
}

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
    connect(this, &PresetBrowser::thumbnailRendered, this, [this](const QString& file) {
        for (int i = 0; i < list_->count(); ++i)
            if (list_->item(i)->data(Qt::UserRole).toString() == file)
                list_->item(i)->setIcon(QIcon(QPixmap(cachedThumbnailPath(file))));
    });
    connect(list_, &QListWidget::itemActivated, this, [this](QListWidgetItem* item) {
        emit presetActivated(item->data(Qt::UserRole).toString(),
                             item->data(Qt::UserRole + 1).toBool());
    });
    refresh();
}

void PresetBrowser::refresh() {
    list_->clear();
    const QIcon placeholder = placeholderIcon();
    QStringList missing;
    auto addDir = [&](const QString& dir, bool user) {
        if (dir.isEmpty()) return;
        const QFileInfoList files =
            QDir(dir).entryInfoList({QStringLiteral("*.mgraph")}, QDir::Files, QDir::Name);
        for (const QFileInfo& f : files) {
            const QString png = f.absolutePath() + "/" + f.completeBaseName() + ".png";
            QIcon icon = placeholder;
            if (QFileInfo::exists(png)) {
                icon = QIcon(QPixmap(png));
            } else if (const QString cached = cachedThumbnailPath(f.absoluteFilePath());
                       QFileInfo::exists(cached)) {
                icon = QIcon(QPixmap(cached));
            } else {
                missing << f.absoluteFilePath();
            }
            auto* item = new QListWidgetItem(icon, f.completeBaseName(), list_);
            item->setData(Qt::UserRole, f.absoluteFilePath());
            item->setData(Qt::UserRole + 1, user);
            item->setToolTip(QStringLiteral("%1\n%2").arg(
                user ? tr("Your preset") : tr("Built-in preset"), f.absoluteFilePath()));
        }
    };
    addDir(builtinPresetDir(), false);
    addDir(userPresetDir(), true);
    renderMissing(missing);
}

QStringList PresetBrowser::presetFiles() const {
    QStringList files;
    for (int i = 0; i < list_->count(); ++i) files << list_->item(i)->data(Qt::UserRole).toString();
    return files;
}

}  // namespace mg
