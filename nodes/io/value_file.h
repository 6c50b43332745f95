#pragma once
// Saving any port value to a file: what the CLI's `--write NODE.PORT=FILE` does. Images go to
// EXR or PNG by the file's extension (EXR half by default), site sets to JSON; other value
// types have no file format yet and give an mg::Error.
#include <string>

#include "graph/data.h"
#include "image_file.h"

namespace mg {

// Throws mg::Error naming the file (or the value type that cannot be written yet).
void writeDataFile(const DataPtr& value, const std::string& path,
                   const ImageWriteOptions& imageOptions = {});

// The extension files of this port type get by default: ".exr" for images and coordinate
// maps, ".json" for site sets, ".mgbtf" for BTFs and BTF databases.
std::string defaultExtension(PortType type);

}  // namespace mg
