#include "atomic_file.h"

#include <atomic>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "error.h"

namespace mg {

static std::filesystem::path tempPathFor(const std::filesystem::path& path) {
    static std::atomic<unsigned> counter{0};
    std::filesystem::path tmp = path;
    tmp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    return tmp;
}

void writeViaTempFile(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path&)>& writer) {
    const std::filesystem::path tmp = tempPathFor(path);
    try {
        writer(tmp);
        std::error_code ec;
        std::filesystem::rename(tmp, path, ec);
        if (ec) throw Error("cannot replace '" + path.string() + "': " + ec.message());
    } catch (...) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw;
    }
}

void writeFileAtomic(const std::filesystem::path& path, const std::string& bytes) {
    writeViaTempFile(path, [&](const std::filesystem::path& tmp) {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) throw Error("cannot write '" + path.string() + "': cannot create a file there");
        const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                        std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
        if (std::fclose(f) != 0 || !ok)
            throw Error("cannot write '" + path.string() + "': write failed (disk full?)");
    });
}

std::string readFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open '" + path.string() + "': no such file or not readable");
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw Error("cannot read '" + path.string() + "'");
    return s.str();
}

}  // namespace mg
