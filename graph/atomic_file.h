#pragma once
// Writing files so that nothing is lost: data goes to a temporary file beside the target,
// which is renamed over it only once complete. A failed write leaves the old file untouched.
#include <filesystem>
#include <functional>
#include <string>

namespace mg {

// Writes `bytes` to `path` atomically. Throws mg::Error naming the file on failure.
void writeFileAtomic(const std::filesystem::path& path, const std::string& bytes);

// For libraries that write by file name (OpenEXR, libpng): `writer` writes to the temporary
// path it is given; on success the temporary replaces `path`, on exception it is removed.
void writeViaTempFile(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temp)>& writer);

// Reads a whole file; throws mg::Error naming it when missing or unreadable.
std::string readFile(const std::filesystem::path& path);

}  // namespace mg
