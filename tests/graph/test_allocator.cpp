// configureAllocator: after it, a freed image-sized buffer is reused without page faults, also
// when a pool thread allocates it (a silent no-op here once cost crack.voronoi a third).
#include <QtTest>
#include <sys/resource.h>

#include <cstring>
#include <memory>
#include <thread>

#include "graph/allocator.h"
#include "graph/image.h"

namespace {

long minorFaults() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_minflt;
}

// Page faults taken while a new thread creates and fills five 1024² images.
long faultsForImages() {
    const long before = minorFaults();
    std::thread worker([] {
        std::unique_ptr<mg::Image> images[5];
        for (auto& image : images)
            image = std::make_unique<mg::Image>(mg::Image::single(1024, 1024, "height", 1.0f));
    });
    worker.join();
    return minorFaults() - before;
}

}  // namespace

class TestAllocator : public QObject {
    Q_OBJECT
private slots:
    void freedImagesAreReusedWithoutFaults() {
#if !defined(__GLIBC__)
        QSKIP("the allocator settings are glibc's");
#endif
#if defined(__SANITIZE_ADDRESS__)
        QSKIP("AddressSanitizer brings its own allocator");
#endif
        mg::configureAllocator();
        faultsForImages();  // the first round maps the memory
        const long pages = 5 * 1024 * 1024 * sizeof(float) / 4096;
        const long faults = faultsForImages();
        QVERIFY2(faults < pages / 10,
                 qPrintable(QString("%1 page faults for %2 pages").arg(faults).arg(pages)));
    }
};

QTEST_APPLESS_MAIN(TestAllocator)
#include "test_allocator.moc"
