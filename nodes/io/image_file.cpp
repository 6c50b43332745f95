#include "image_file.h"

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringVectorAttribute.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "graph/parallel.h"

namespace mg {

namespace {

// Header attribute holding the channel order MesoGraph wrote: EXR lists channels
// alphabetically, which would scramble e.g. a 29-channel feature map ("f10" before "f2").
constexpr const char* kChannelOrderAttribute = "mesographChannelOrder";

// Refuse sizes whose pixel buffer could not sensibly be allocated (a corrupt header must give
// an error, not an out-of-memory kill).
constexpr uint64_t kMaxImageFloats = uint64_t(1) << 32;  // 16 GiB of float32

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

void checkReadable(const std::string& path) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw Error("cannot open '" + path + "': no such file");
    if (std::filesystem::is_directory(status))
        throw Error("cannot open '" + path + "': it is a folder, not an image file");
}

void checkSize(const std::string& path, int64_t width, int64_t height, int64_t channels) {
    if (width <= 0 || height <= 0)
        throw Error(path + ": image has an empty data window (" + std::to_string(width) + "x" +
                    std::to_string(height) + ")");
    if (width > 65536 || height > 65536 ||
        uint64_t(width) * uint64_t(height) * uint64_t(channels) > kMaxImageFloats)
        throw Error(path + ": image of " + std::to_string(width) + "x" + std::to_string(height) +
                    "x" + std::to_string(channels) + " values is too large to load");
}

bool isAlphaChannel(const std::string& name) {
    return name == "A" || (name.size() > 2 && name.compare(name.size() - 2, 2, ".A") == 0);
}

// ---------------------------------------------------------------------------------------------
// OpenEXR

// Within each layer ("diffuse.R" is channel R of layer "diffuse"), R, G, B, A come first in
// that order, then the other channels alphabetically (the file's order).
std::vector<std::string> conventionalChannelOrder(std::vector<std::string> names) {
    auto layerOf = [](const std::string& n) {
        const auto dot = n.rfind('.');
        return dot == std::string::npos ? std::string() : n.substr(0, dot);
    };
    auto rankOf = [](const std::string& n) {
        const auto dot = n.rfind('.');
        const std::string base = dot == std::string::npos ? n : n.substr(dot + 1);
        static const char* const order[] = {"R", "G", "B", "A"};
        for (int i = 0; i < 4; ++i)
            if (base == order[i]) return i;
        return 4;
    };
    std::stable_sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
        const std::string la = layerOf(a), lb = layerOf(b);
        if (la != lb) return la < lb;
        return rankOf(a) < rankOf(b);
    });
    return names;
}

Image readExr(const std::string& path) {
    try {
        Imf::InputFile file(path.c_str());
        const Imf::Header& header = file.header();
        const Imath::Box2i dataWindow = header.dataWindow();
        const int64_t width = int64_t(dataWindow.max.x) - dataWindow.min.x + 1;
        const int64_t height = int64_t(dataWindow.max.y) - dataWindow.min.y + 1;

        std::vector<std::string> names;
        for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
            if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
                throw Error(path + ": channel '" + it.name() +
                            "' is subsampled, which is not supported");
            names.emplace_back(it.name());
        }
        if (names.empty()) throw Error(path + ": the EXR file has no channels");
        checkSize(path, width, height, int64_t(names.size()));

        // Keep the order MesoGraph wrote if the attribute still matches the channels.
        std::vector<std::string> ordered = conventionalChannelOrder(names);
        if (const auto* attr =
                header.findTypedAttribute<Imf::StringVectorAttribute>(kChannelOrderAttribute)) {
            std::vector<std::string> stored = attr->value();
            std::vector<std::string> sorted = stored;
            std::sort(sorted.begin(), sorted.end());
            std::vector<std::string> fileSorted = names;
            std::sort(fileSorted.begin(), fileSorted.end());
            if (sorted == fileSorted) ordered = std::move(stored);
        }

        Image image(int(width), int(height), ordered);
        Imf::FrameBuffer frameBuffer;
        for (int c = 0; c < image.channelCount(); ++c)
            // OpenEXR converts half and uint channels to the float slice.
            frameBuffer.insert(image.channelName(c),
                               Imf::Slice::Make(Imf::FLOAT, image.channel(c), dataWindow,
                                                sizeof(float), sizeof(float) * size_t(width)));
        file.setFrameBuffer(frameBuffer);
        file.readPixels(dataWindow.min.y, dataWindow.max.y);
        return image;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error("cannot read EXR file '" + path + "': " + e.what());
    }
}

// An Imf::OStream over a FILE* that remembers write failures: OutputFile writes its line
// offset table from its destructor, where it swallows errors, so failures are checked here.
class ExrFileStream final : public Imf::OStream {
public:
    ExrFileStream(const std::filesystem::path& temp, const std::string& target)
        : Imf::OStream(target.c_str()), target_(target) {
        file_ = std::fopen(temp.c_str(), "wb");
        if (!file_)
            throw Error("cannot write '" + target + "': cannot create a file in its folder (" +
                        std::strerror(errno) + ")");
    }
    ~ExrFileStream() override {
        if (file_) std::fclose(file_);
    }
    void write(const char c[], int n) override {
        if (std::fwrite(c, 1, size_t(n), file_) != size_t(n)) {
            failed_ = true;
            throw Error("cannot write '" + target_ + "': write failed (" + std::strerror(errno) +
                        ")");
        }
    }
    uint64_t tellp() override { return uint64_t(ftello(file_)); }
    void seekp(uint64_t pos) override {
        if (fseeko(file_, off_t(pos), SEEK_SET) != 0) {
            failed_ = true;
            throw Error("cannot write '" + target_ + "': seek failed");
        }
    }
    // Flushes to disk and closes; throws if anything failed on the way.
    void finish() {
        errno = 0;
        const bool ok = !failed_ && std::fflush(file_) == 0 && ::fsync(fileno(file_)) == 0 &&
                        !std::ferror(file_);
        const bool closed = std::fclose(file_) == 0;
        file_ = nullptr;
        if (!ok || !closed)
            throw Error("cannot write '" + target_ + "': write failed (" +
                        (errno ? std::strerror(errno) : "disk full?") + ")");
    }

private:
    std::string target_;
    std::FILE* file_ = nullptr;
    bool failed_ = false;
};

void writeExr(const Image& image, const std::string& path, bool half) {
    std::set<std::string> seen;
    for (const auto& name : image.channelNames()) {
        if (name.empty()) throw Error("cannot write '" + path + "': a channel has no name");
        if (!seen.insert(name).second)
            throw Error("cannot write '" + path + "': channel name '" + name +
                        "' appears twice (EXR channel names must be unique)");
    }
    try {
        const int width = image.width(), height = image.height(), channels = image.channelCount();
        Imf::Header header(width, height);
        header.compression() = Imf::ZIP_COMPRESSION;
        for (int c = 0; c < channels; ++c)
            header.channels().insert(image.channelName(c),
                                     Imf::Channel(half ? Imf::HALF : Imf::FLOAT));
        header.insert(kChannelOrderAttribute, Imf::StringVectorAttribute(image.channelNames()));

        // OpenEXR does not convert float slices to half channels, so half data is converted
        // here, a block of rows at a time to bound the extra memory.
        const int rowsPerBlock = half ? 64 : height;
        std::vector<Imath::half> halves;
        if (half) halves.resize(size_t(channels) * width * std::min(rowsPerBlock, height));

        writeViaTempFile(path, [&](const std::filesystem::path& temp) {
            ExrFileStream stream(temp, path);
            {
                Imf::OutputFile file(stream, header);
                for (int y0 = 0; y0 < height; y0 += rowsPerBlock) {
                    const int rows = std::min(rowsPerBlock, height - y0);
                    const size_t blockValues = size_t(width) * rows;
                    Imf::FrameBuffer frameBuffer;
                    for (int c = 0; c < channels; ++c) {
                        const float* source = image.row(c, y0);
                        if (half) {
                            Imath::half* block = halves.data() + c * blockValues;
                            parallelFor(0, int64_t(blockValues), 1 << 14,
                                        [&](int64_t a, int64_t b) {
                                            for (int64_t i = a; i < b; ++i)
                                                block[i] = Imath::half(source[i]);
                                        });
                            frameBuffer.insert(
                                image.channelName(c),
                                Imf::Slice::Make(Imf::HALF, block, Imath::V2i(0, y0), width, rows));
                        } else {
                            frameBuffer.insert(image.channelName(c),
                                               Imf::Slice::Make(Imf::FLOAT, source,
                                                                Imath::V2i(0, y0), width, rows));
                        }
                    }
                    file.setFrameBuffer(frameBuffer);
                    file.writePixels(rows);
                }
            }
            stream.finish();
        });
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error("cannot write EXR file '" + path + "': " + e.what());
    }
}

// ---------------------------------------------------------------------------------------------
// PNG. libpng reports errors by longjmp. The functions that call setjmp hold only trivially
// destructible locals, and every C++ object they use (buffers, the FILE guard, the png structs'
// owner) lives in a caller, so a longjmp never skips a destructor.

struct PngErrorState {
    char message[512] = {};
    char ioDetail[256] = {};  // an I/O failure's description, formatted before png_error
};

void pngError(png_structp png, png_const_charp message) {
    auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
    std::snprintf(state->message, sizeof state->message, "%s", message ? message : "error");
    png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}

[[noreturn]] void pngIoError(png_structp png) {
    auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
    std::snprintf(state->ioDetail, sizeof state->ioDetail, "write failed (%s)",
                  errno ? std::strerror(errno) : "disk full?");
    png_error(png, state->ioDetail);
}  // libpng warnings are not the user's concern

void pngReadFromFile(png_structp png, png_bytep data, size_t length) {
    auto* file = static_cast<std::FILE*>(png_get_io_ptr(png));
    if (std::fread(data, 1, length, file) != length)
        png_error(png, std::feof(file) ? "unexpected end of file (truncated?)" : "read error");
}

void pngWriteToFile(png_structp png, png_bytep data, size_t length) {
    auto* file = static_cast<std::FILE*>(png_get_io_ptr(png));
    if (std::fwrite(data, 1, length, file) != length) pngIoError(png);
}

void pngFlushFile(png_structp png) {
    auto* file = static_cast<std::FILE*>(png_get_io_ptr(png));
    if (std::fflush(file) != 0) pngIoError(png);
}

struct FileCloser {
    std::FILE* file = nullptr;
    ~FileCloser() {
        if (file) std::fclose(file);
    }
};

struct PngReadStructs {
    png_structp png = nullptr;
    png_infop info = nullptr;
    ~PngReadStructs() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

struct PngWriteStructs {
    png_structp png = nullptr;
    png_infop info = nullptr;
    ~PngWriteStructs() { png_destroy_write_struct(&png, info ? &info : nullptr); }
};

struct PngLayout {
    png_uint_32 width = 0, height = 0;
    int channels = 0, bitDepth = 0;
    size_t rowBytes = 0;
};

// Reads the header and sets up expansion to 8/16-bit gray, gray+alpha, RGB or RGBA.
bool pngReadLayout(png_structp png, png_infop info, PngLayout* layout) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_read_info(png, info);
    const int colorType = png_get_color_type(png, info);
    const int bitDepth = png_get_bit_depth(png, info);
    if (colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (colorType == PNG_COLOR_TYPE_GRAY && bitDepth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    layout->width = png_get_image_width(png, info);
    layout->height = png_get_image_height(png, info);
    layout->channels = png_get_channels(png, info);
    layout->bitDepth = png_get_bit_depth(png, info);
    layout->rowBytes = png_get_rowbytes(png, info);
    return true;
}

bool pngReadRows(png_structp png, png_bytepp rows) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_read_image(png, rows);
    png_read_end(png, nullptr);
    return true;
}

Image readPng(const std::string& path) {
    FileCloser file{std::fopen(path.c_str(), "rb")};
    if (!file.file) throw Error("cannot open '" + path + "': " + std::strerror(errno));
    unsigned char signature[8] = {};
    if (std::fread(signature, 1, 8, file.file) != 8 || png_sig_cmp(signature, 0, 8) != 0)
        throw Error("cannot read PNG file '" + path + "': not a PNG file");

    PngErrorState error;
    PngReadStructs structs;
    structs.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, pngError, pngWarning);
    if (structs.png) structs.info = png_create_info_struct(structs.png);
    if (!structs.png || !structs.info)
        throw Error("cannot read PNG file '" + path + "': out of memory");
    png_set_read_fn(structs.png, file.file, pngReadFromFile);
    png_set_sig_bytes(structs.png, 8);

    PngLayout layout;
    if (!pngReadLayout(structs.png, structs.info, &layout))
        throw Error("cannot read PNG file '" + path + "': " + error.message);
    checkSize(path, layout.width, layout.height, layout.channels);
    if (layout.channels < 1 || layout.channels > 4 ||
        (layout.bitDepth != 8 && layout.bitDepth != 16))
        throw Error("cannot read PNG file '" + path + "': unexpected layout of " +
                    std::to_string(layout.channels) + " channels at " +
                    std::to_string(layout.bitDepth) + " bits");

    std::vector<unsigned char> bytes(layout.rowBytes * layout.height);
    std::vector<png_bytep> rows(layout.height);
    for (png_uint_32 y = 0; y < layout.height; ++y) rows[y] = bytes.data() + y * layout.rowBytes;
    if (!pngReadRows(structs.png, rows.data()))
        throw Error("cannot read PNG file '" + path + "': " + error.message);

    static const std::vector<std::string> namesByCount[5] = {
        {}, {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    Image image(int(layout.width), int(layout.height), namesByCount[layout.channels]);
    const int channels = layout.channels, width = int(layout.width);
    const bool sixteen = layout.bitDepth == 16;
    parallelForRows(image.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const unsigned char* row = rows[y];
            for (int c = 0; c < channels; ++c) {
                float* out = image.row(c, y);
                if (sixteen) {
                    for (int x = 0; x < width; ++x) {
                        const unsigned char* p = row + 2 * (size_t(x) * channels + c);
                        out[x] = float((unsigned(p[0]) << 8) | p[1]) / 65535.0f;
                    }
                } else {
                    for (int x = 0; x < width; ++x)
                        out[x] = float(row[size_t(x) * channels + c]) / 255.0f;
                }
            }
        }
    });
    return image;
}

bool pngWriteRows(png_structp png, png_infop info, std::FILE* file, png_uint_32 width,
                  png_uint_32 height, int bitDepth, int colorType, png_bytepp rows) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_write_fn(png, file, pngWriteToFile, pngFlushFile);
    png_set_IHDR(png, info, width, height, bitDepth, colorType, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_write_image(png, rows);
    png_write_end(png, nullptr);
    return true;
}

void writePng(const Image& image, const std::string& path, bool sixteen) {
    const int channels = image.channelCount();
    if (channels > 4)
        throw Error("cannot write '" + path +
                    "': PNG stores 1 to 4 channels (gray, gray+alpha, "
                    "RGB, RGBA) but the image has " +
                    std::to_string(channels) + "; write it as .exr instead");
    static const int colorTypes[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                      PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
    const int width = image.width(), height = image.height();
    const size_t bytesPerSample = sixteen ? 2 : 1;
    const size_t rowBytes = size_t(width) * channels * bytesPerSample;

    // Quantise: clamp to [0,1] (NaN → 0), round to nearest; PNG samples are big-endian.
    std::vector<unsigned char> bytes(rowBytes * height);
    parallelForRows(height, [&](int y0, int y1) {
        const float scale = sixteen ? 65535.0f : 255.0f;
        for (int y = y0; y < y1; ++y) {
            unsigned char* row = bytes.data() + size_t(y) * rowBytes;
            for (int c = 0; c < channels; ++c) {
                const float* in = image.row(c, y);
                for (int x = 0; x < width; ++x) {
                    const float v = in[x] > 0.0f ? std::min(in[x], 1.0f) : 0.0f;
                    const unsigned q = unsigned(v * scale + 0.5f);
                    const size_t i = size_t(x) * channels + c;
                    if (sixteen) {
                        row[2 * i] = (unsigned char)(q >> 8);
                        row[2 * i + 1] = (unsigned char)(q & 0xFF);
                    } else {
                        row[i] = (unsigned char)q;
                    }
                }
            }
        }
    });
    std::vector<png_bytep> rows(height);
    for (int y = 0; y < height; ++y) rows[y] = bytes.data() + size_t(y) * rowBytes;

    writeViaTempFile(path, [&](const std::filesystem::path& temp) {
        FileCloser file{std::fopen(temp.c_str(), "wb")};
        if (!file.file)
            throw Error("cannot write '" + path + "': cannot create a file in its folder (" +
                        std::strerror(errno) + ")");
        PngErrorState error;
        PngWriteStructs structs;
        structs.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, pngError, pngWarning);
        if (structs.png) structs.info = png_create_info_struct(structs.png);
        if (!structs.png || !structs.info)
            throw Error("cannot write '" + path + "': out of memory");
        if (!pngWriteRows(structs.png, structs.info, file.file, png_uint_32(width),
                          png_uint_32(height), sixteen ? 16 : 8, colorTypes[channels], rows.data()))
            throw Error("cannot write '" + path + "': " + error.message);
        errno = 0;
        const bool ok = std::fflush(file.file) == 0 && ::fsync(fileno(file.file)) == 0;
        const bool closed = std::fclose(file.file) == 0;
        file.file = nullptr;
        if (!ok || !closed)
            throw Error("cannot write '" + path + "': write failed (" +
                        (errno ? std::strerror(errno) : "disk full?") + ")");
    });
}

}  // namespace

ImageFormat imageFormatForPath(const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (ext == ".exr") return ImageFormat::Exr;
    if (ext == ".png") return ImageFormat::Png;
    throw Error("'" + path + "': unsupported image file type" +
                (ext.empty() ? std::string(" (no extension)") : " '" + ext + "'") +
                "; supported: .exr, .png");
}

ImageWriteOptions::Depth parseImageDepth(const std::string& text) {
    using D = ImageWriteOptions::Depth;
    if (text == "auto") return D::Auto;
    if (text == "8") return D::U8;
    if (text == "16") return D::U16;
    if (text == "half") return D::Half;
    if (text == "float") return D::Float;
    throw Error("unknown image depth '" + text + "'; use auto, 8, 16, half or float");
}

Image readImageFile(const std::string& path) {
    const ImageFormat format = imageFormatForPath(path);
    checkReadable(path);
    return format == ImageFormat::Exr ? readExr(path) : readPng(path);
}

void writeImageFile(const Image& image, const std::string& path, const ImageWriteOptions& options) {
    using D = ImageWriteOptions::Depth;
    const ImageFormat format = imageFormatForPath(path);
    if (image.empty()) throw Error("cannot write '" + path + "': the image is empty");
    if (format == ImageFormat::Exr) {
        if (options.depth == D::U8 || options.depth == D::U16)
            throw Error("cannot write '" + path + "': EXR stores half or float, not " +
                        (options.depth == D::U8 ? "8" : "16") +
                        "-bit integers; use depth half or float, or a .png file");
        if (options.srgb)
            throw Error("cannot write '" + path + "': EXR files hold linear values; sRGB "
                        "encoding is for PNG previews");
        writeExr(image, path, options.depth != D::Float);
    } else {
        if (options.depth == D::Half || options.depth == D::Float)
            throw Error("cannot write '" + path + "': PNG stores 8 or 16-bit integers, not " +
                        (options.depth == D::Half ? "half" : "float") +
                        "; use depth 8 or 16, or an .exr file");
        if (options.srgb) {
            Image encoded = image;
            encodeSrgbInPlace(encoded);
            writePng(encoded, path, options.depth != D::U8);
        } else {
            writePng(image, path, options.depth != D::U8);
        }
    }
}

void decodeSrgbInPlace(Image& image) {
    for (int c = 0; c < image.channelCount(); ++c) {
        if (isAlphaChannel(image.channelName(c))) continue;
        float* p = image.channel(c);
        parallelFor(0, int64_t(image.pixelCount()), 1 << 14, [p](int64_t a, int64_t b) {
            for (int64_t i = a; i < b; ++i) {
                const float v = p[i];
                p[i] = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
            }
        });
    }
}

void encodeSrgbInPlace(Image& image) {
    for (int c = 0; c < image.channelCount(); ++c) {
        if (isAlphaChannel(image.channelName(c))) continue;
        float* p = image.channel(c);
        parallelFor(0, int64_t(image.pixelCount()), 1 << 14, [p](int64_t a, int64_t b) {
            for (int64_t i = a; i < b; ++i) {
                const float v = std::max(0.0f, p[i]);
                p[i] = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
            }
        });
    }
}

}  // namespace mg
