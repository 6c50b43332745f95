#pragma once
// The preset browser: the graphs in the repository's presets/ folder and in the user's own
// preset folder (XDG data dir), with their thumbnails: a PNG beside the .mgraph when there is
// one, else one rendered here (the graph's first output with a picture, at a 128² working
// size) on a low-priority worker thread and cached on disk by the file's content hash.
#include <QWidget>

#include "graph/cancel.h"
#include "graph/registry.h"

class QListWidget;
class QThread;

namespace mg {

class PresetBrowser : public QWidget {
    Q_OBJECT
public:
    explicit PresetBrowser(QWidget* parent = nullptr);
    ~PresetBrowser() override;  // cancels and joins the thumbnail worker

    // The node types presets are loaded with; setting it starts rendering missing thumbnails.
    void setRegistry(const NodeRegistry* registry);
    // <CacheLocation>/preset-thumbnails, and the cached thumbnail of a preset (by the SHA-1 of
    // its bytes, so an edited preset gets a new one).
    static QString thumbnailCacheDir();
    static QString cachedThumbnailPath(const QString& presetFile);
    bool isRenderingThumbnails() const { return worker_ != nullptr; }

    // MESOGRAPH_PRESETS, else presets/ found relative to the executable (build/bin/../../presets,
    // ../share/mesograph/presets).
    static QString builtinPresetDir();
    // <AppDataLocation>/presets, created on demand.
    static QString userPresetDir();

    QListWidget* list() const { return list_; }
    QStringList presetFiles() const;

public slots:
    void refresh();

signals:
    void presetActivated(const QString& path, bool isUserPreset);
    void thumbnailRendered(const QString& presetFile);  // its cached PNG now exists
    void thumbnailsDone();

private:
    void renderMissing(const QStringList& files);

    QListWidget* list_;
    const NodeRegistry* registry_ = nullptr;
    QThread* worker_ = nullptr;
    CancelToken cancel_;
};

}  // namespace mg
