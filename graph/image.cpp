#include "image.h"

#include "error.h"
#include "hash.h"

namespace mg {

namespace {
void checkShape(int width, int height, const std::vector<std::string>& names) {
    if (width <= 0 || height <= 0)
        throw Error("image size must be positive, got " + std::to_string(width) + "x" +
                    std::to_string(height));
    if (width > 65536 || height > 65536)
        throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                    " exceeds the 65536 limit");
    if (names.empty()) throw Error("an image needs at least one channel");
}
}  // namespace

Image::Image(int width, int height, std::vector<std::string> channelNames, float fill)
    : width_(width), height_(height), names_(std::move(channelNames)) {
    checkShape(width, height, names_);
    pixels_.assign(size_t(width) * size_t(height) * names_.size(), fill);
}

Image Image::uninitialised(int width, int height, std::vector<std::string> channelNames) {
    checkShape(width, height, channelNames);
    Image img;
    img.width_ = width;
    img.height_ = height;
    img.names_ = std::move(channelNames);
    img.pixels_.resize(size_t(width) * size_t(height) * img.names_.size());
    return img;
}

Image Image::single(int width, int height, const std::string& name, float fill) {
    return Image(width, height, {name}, fill);
}

int Image::channelIndex(const std::string& name) const {
    for (int c = 0; c < channelCount(); ++c)
        if (names_[c] == name) return c;
    return -1;
}

float Image::sampleWrapped(float x, float y, int c) const {
    const float fx = std::floor(x), fy = std::floor(y);
    const float tx = x - fx, ty = y - fy;
    const int x0 = wrapIndex(int(fx), width_), y0 = wrapIndex(int(fy), height_);
    const int x1 = x0 + 1 == width_ ? 0 : x0 + 1, y1 = y0 + 1 == height_ ? 0 : y0 + 1;
    const float* p = channel(c);
    const float a = p[size_t(y0) * width_ + x0], b = p[size_t(y0) * width_ + x1];
    const float d = p[size_t(y1) * width_ + x0], e = p[size_t(y1) * width_ + x1];
    return (a + (b - a) * tx) * (1 - ty) + (d + (e - d) * tx) * ty;
}

uint64_t Image::contentHash() const {
    Hasher h;
    h.add("Image").add(width_).add(height_);
    for (const auto& n : names_) h.add(n);
    h.bytes(pixels_.data(), pixels_.size() * sizeof(float));
    return h.value();
}

}  // namespace mg
