#pragma once
// One entry point for every BTF this build reads, chosen by content (then extension):
//   .mgbtf        MesoGraph native (btf_file.h), memory-mapped
//   .btf          Bonn UBO2014 DFMF (import_ubo2014.h), factors kept, values reconstructed
//   a folder      Bonn UBO2003/ATRIUM or UTIA image set (import_image_set.h), decoded to half
// `btf.source` and `mesograph-cli btf sample|slice|convert` go through loadBtf, `btf info`
// through summarizeBtf.
#include <string>

#include "graph/btf.h"
#include "graph/cancel.h"

namespace mg {

struct BtfLoadOptions {
    const CancelToken* cancel = nullptr;
    ProgressFn progress;
};

// Loads any supported BTF. Throws mg::Error naming the file (and the field at fault) for a
// missing, unrecognised, truncated or inconsistent input.
BtfPtr loadBtf(const std::string& path, const BtfLoadOptions& options = {});

// What `btf info` shows, read with as little work as each format allows: a .mgbtf is
// memory-mapped and validated, a UBO2014 file's header is parsed, an image set's file names are
// scanned once and only its first image is decoded (for the size). So a set whose images
// differ in size or hold a corrupt file passes here; loadBtf (and `btf convert`) report it.
struct BtfSummary {
    std::string format;       // "mgbtf", "ubo2014" or "image-set"
    std::string description;  // one line: format, variant, sampling, e.g. "ubo2014 (Bonn DFMF
                              // '!DFMF08FCR', meta version 4, colour model 11, …)"
    int width = 0, height = 0;
    AngularSampling lights, views;
    uint64_t bytes = 0;  // on disk: the file's size, or the sum of an image set's images
};
BtfSummary summarizeBtf(const std::string& path);

}  // namespace mg
