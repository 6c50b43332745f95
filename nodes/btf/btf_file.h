#pragma once
// The native BTF file format, .mgbtf (byte layout in docs/formats.md, "BTF files"):
// little-endian, versioned header with sizes and the light/view direction lists, then a
// 64-byte-aligned payload of half RGB in the BtfData layout. Read by memory-mapping: the Btf
// returned reads the mapped halves directly. Every size is validated against the file length.
#include <filesystem>
#include <memory>
#include <string>

#include "graph/btf.h"

namespace mg {

inline constexpr char kMgbtfMagic[8] = {'M', 'G', 'B', 'T', 'F', '\r', '\n', '\x1a'};
inline constexpr uint32_t kMgbtfVersion = 1;
inline constexpr size_t kMgbtfFixedHeaderBytes = 56;  // up to the direction lists

// Writes any Btf as .mgbtf, atomically (a temporary file renamed over `path`).
void writeMgbtf(const std::filesystem::path& path, const Btf& btf);

// Memory-maps an .mgbtf file. Throws mg::Error naming the file and the field at fault for a
// wrong magic, an unsupported version/layout, or sizes inconsistent with the file length.
std::shared_ptr<const Btf> openMgbtf(const std::filesystem::path& path);

// Reading any supported BTF (native, Bonn, UTIA) by content: loadBtf in btf_loader.h.

}  // namespace mg
