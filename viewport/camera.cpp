#include "viewport/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace mg {

namespace {
float radians(float degrees) {
    return degrees * 0.017453292519943295f;
}
}  // namespace

glm::vec3 OrbitCamera::forward() const {
    const float yaw = radians(yawDegrees), pitch = radians(pitchDegrees);
    return -glm::vec3(std::cos(pitch) * std::sin(yaw), std::sin(pitch),
                      std::cos(pitch) * std::cos(yaw));
}

glm::vec3 OrbitCamera::up() const {
    const float yaw = radians(yawDegrees), pitch = radians(pitchDegrees);
    return glm::vec3(-std::sin(pitch) * std::sin(yaw), std::cos(pitch),
                     -std::sin(pitch) * std::cos(yaw));
}

glm::vec3 OrbitCamera::right() const {
    return glm::normalize(glm::cross(forward(), up()));
}

glm::vec3 OrbitCamera::position() const {
    return target - distance * forward();
}

glm::mat4 OrbitCamera::view() const {
    return glm::lookAt(position(), target, up());
}

glm::mat4 OrbitCamera::projection(float aspect) const {
    const float nearPlane = std::max(1e-3f, distance * 0.02f);
    const float farPlane = distance * 20.0f + 10.0f;
    return glm::perspective(radians(fovYDegrees), std::max(aspect, 1e-3f), nearPlane, farPlane);
}

void OrbitCamera::orbit(float deltaYawDegrees, float deltaPitchDegrees) {
    yawDegrees = std::fmod(yawDegrees + deltaYawDegrees, 360.0f);
    pitchDegrees = std::clamp(pitchDegrees + deltaPitchDegrees, -89.5f, 89.5f);
}

void OrbitCamera::pan(float dxPixels, float dyPixels, int viewportHeightPixels) {
    // One pixel moves the target by the size of a pixel at the target's depth.
    const float worldPerPixel = 2.0f * distance * std::tan(radians(fovYDegrees) / 2.0f) /
                                float(std::max(1, viewportHeightPixels));
    target += (-dxPixels * right() + dyPixels * up()) * worldPerPixel;
}

void OrbitCamera::zoom(float wheelSteps) {
    distance = std::clamp(distance * std::exp(-0.15f * wheelSteps), 0.05f, 1000.0f);
}

void OrbitCamera::frame(const glm::vec3& lo, const glm::vec3& hi, float aspect) {
    frameSphere(0.5f * (lo + hi), 0.5f * glm::length(hi - lo), aspect);
}

void OrbitCamera::frameSphere(const glm::vec3& centre, float radius, float aspect) {
    target = centre;
    radius = std::max(1e-3f, radius);
    const float halfY = radians(fovYDegrees) / 2.0f;
    const float halfX = std::atan(std::tan(halfY) * std::max(aspect, 1e-3f));
    distance = 1.05f * radius / std::sin(std::min(halfX, halfY));
}

}  // namespace mg
