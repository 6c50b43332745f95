#pragma once
// A read-only memory mapping of a whole regular file, unmapped on destruction. The native BTF
// and database readers validate sizes against size() before touching data().
#include <cstddef>
#include <filesystem>
#include <string>

namespace mg {

class MappedFile {
public:
    // `what` names the kind of file in messages ("BTF file" → "cannot open BTF file '…': …").
    MappedFile(const std::filesystem::path& path, const std::string& what);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    const unsigned char* data() const { return data_; }
    size_t size() const { return size_; }

private:
    const unsigned char* data_ = nullptr;
    size_t size_ = 0;
};

}  // namespace mg
