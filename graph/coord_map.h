#pragma once
// CoordMap: the result of synthesis. For every target texel, the source texel it copies
// (integer coordinates into the source, stored as float to allow sub-texel maps) and the
// material it comes from (an index into a database; 0 for a single source).
#include <cstdint>
#include <vector>

#include "data.h"

namespace mg {

class CoordMap final : public Data {
public:
    CoordMap() = default;
    CoordMap(int width, int height, int sourceWidth, int sourceHeight);

    PortType portType() const override { return PortType::CoordMap; }
    size_t memoryBytes() const override;
    uint64_t contentHash() const override;

    int width() const { return width_; }
    int height() const { return height_; }
    int sourceWidth() const { return sourceWidth_; }
    int sourceHeight() const { return sourceHeight_; }

    float& u(int x, int y) { return u_[size_t(y) * width_ + x]; }
    float& v(int x, int y) { return v_[size_t(y) * width_ + x]; }
    int32_t& material(int x, int y) { return material_[size_t(y) * width_ + x]; }
    float u(int x, int y) const { return u_[size_t(y) * width_ + x]; }
    float v(int x, int y) const { return v_[size_t(y) * width_ + x]; }
    int32_t material(int x, int y) const { return material_[size_t(y) * width_ + x]; }

    std::vector<float>& uPlane() { return u_; }
    std::vector<float>& vPlane() { return v_; }
    std::vector<int32_t>& materialPlane() { return material_; }
    const std::vector<float>& uPlane() const { return u_; }
    const std::vector<float>& vPlane() const { return v_; }
    const std::vector<int32_t>& materialPlane() const { return material_; }

private:
    int width_ = 0, height_ = 0, sourceWidth_ = 0, sourceHeight_ = 0;
    std::vector<float> u_, v_;
    std::vector<int32_t> material_;
};

using CoordMapPtr = std::shared_ptr<const CoordMap>;

}  // namespace mg
