#pragma once
// Image: W×H pixels, N named float32 channels, planar storage (channel-major, then rows).
// A heightfield is a 1-channel image ("height"), a density a 1-channel image in [0,1],
// features a 29-channel image. Addressing helpers wrap around: textures are tileable.
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "data.h"

namespace mg {

// Pixel storage: a std::vector whose resize() leaves new floats uninitialised (default-
// initialisation), so an image that a pass writes completely is not first filled with zeros
// (a 1024² output is 4 MB of stores). Every other operation is std::vector's.
template <typename T>
struct DefaultInitAllocator : std::allocator<T> {
    template <typename U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    using std::allocator<T>::allocator;
    template <typename U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <typename U, typename... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};
using PixelBuffer = std::vector<float, DefaultInitAllocator<float>>;

// Wraps an integer coordinate into [0, n).
inline int wrapIndex(int i, int n) {
    int r = i % n;
    return r < 0 ? r + n : r;
}

// Wraps i into [0, n) for i in [-n, 2n) without a division (hot loops).
inline int wrapNear(int i, int n) { return i < 0 ? i + n : (i >= n ? i - n : i); }

// floor(t) for |t| < 2³¹ in four instructions (the baseline x86-64 target has no rounding
// instruction: std::floor is a long sequence there).
inline int floorToInt(float t) {
    const int i = int(t);
    return i - int(t < float(i));
}

class Image final : public Data {
public:
    Image() = default;
    Image(int width, int height, std::vector<std::string> channelNames, float fill = 0.0f);
    // Convenience: a 1-channel image named `name`.
    static Image single(int width, int height, const std::string& name = "height",
                        float fill = 0.0f);
    // An image whose pixels are left uninitialised: for outputs that a pass writes in full.
    static Image uninitialised(int width, int height, std::vector<std::string> channelNames);

    PortType portType() const override { return PortType::Image; }
    size_t memoryBytes() const override { return sizeof(*this) + pixels_.size() * sizeof(float); }
    uint64_t contentHash() const override;

    int width() const { return width_; }
    int height() const { return height_; }
    int channelCount() const { return int(names_.size()); }
    size_t pixelCount() const { return size_t(width_) * size_t(height_); }
    bool empty() const { return pixels_.empty(); }
    const std::vector<std::string>& channelNames() const { return names_; }
    const std::string& channelName(int c) const { return names_[c]; }
    int channelIndex(const std::string& name) const;  // -1 if absent
    void setChannelName(int c, std::string name) { names_[c] = std::move(name); }

    float* channel(int c) { return pixels_.data() + size_t(c) * pixelCount(); }
    const float* channel(int c) const { return pixels_.data() + size_t(c) * pixelCount(); }
    float* row(int c, int y) { return channel(c) + size_t(y) * width_; }
    const float* row(int c, int y) const { return channel(c) + size_t(y) * width_; }

    float& at(int x, int y, int c = 0) { return pixels_[index(x, y, c)]; }
    float at(int x, int y, int c = 0) const { return pixels_[index(x, y, c)]; }
    float atWrapped(int x, int y, int c = 0) const {
        return at(wrapIndex(x, width_), wrapIndex(y, height_), c);
    }
    // Bilinear sample at continuous pixel coordinates (pixel centres at integer + 0.5
    // are NOT assumed: sample (x, y) hits pixel (x, y) exactly), wrapping at the edges.
    float sampleWrapped(float x, float y, int c = 0) const;

    PixelBuffer& pixels() { return pixels_; }
    const PixelBuffer& pixels() const { return pixels_; }

    bool sameShape(const Image& o) const {
        return width_ == o.width_ && height_ == o.height_ && names_.size() == o.names_.size();
    }
    bool operator==(const Image& o) const {
        return width_ == o.width_ && height_ == o.height_ && names_ == o.names_ &&
               pixels_ == o.pixels_;
    }

private:
    size_t index(int x, int y, int c) const {
        return size_t(c) * pixelCount() + size_t(y) * width_ + size_t(x);
    }
    int width_ = 0, height_ = 0;
    std::vector<std::string> names_;
    PixelBuffer pixels_;
};

using ImagePtr = std::shared_ptr<const Image>;

}  // namespace mg
