#pragma once
// The preset browser: the graphs in the repository's presets/ folder and in the user's own
// preset folder (XDG data dir), with their thumbnails (a PNG beside each .mgraph).
#include <QWidget>

class QListWidget;

namespace mg {

class PresetBrowser : public QWidget {
    Q_OBJECT
public:
    explicit PresetBrowser(QWidget* parent = nullptr);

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

private:
    QListWidget* list_;
};

}  // namespace mg
