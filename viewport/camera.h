#pragma once
// The viewport's orbit camera: a target point, a distance and two angles. Pure maths (glm), so
// the widget, the offscreen renderer and the CPU reference path share the exact matrices.
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace mg {

struct OrbitCamera {
    glm::vec3 target{0.0f};
    float distance = 4.0f;
    float yawDegrees = 30.0f;    // around +y; 0 looks from +z towards -z
    float pitchDegrees = 25.0f;  // elevation above the xz plane, clamped to [-90, 90]
    float fovYDegrees = 35.0f;

    glm::vec3 position() const;
    glm::vec3 forward() const;  // unit, from the eye to the target
    glm::vec3 up() const;       // unit, perpendicular to forward (defined at the poles too)
    glm::vec3 right() const;
    glm::mat4 view() const;
    // Near and far planes follow the distance so depth precision suits any zoom.
    glm::mat4 projection(float aspect) const;

    // Interaction, in the units a mouse delivers.
    void orbit(float deltaYawDegrees, float deltaPitchDegrees);
    void pan(float dxPixels, float dyPixels, int viewportHeightPixels);
    void zoom(float wheelSteps);  // positive: closer
    // Centres the box and backs off until its bounding sphere fits the view.
    void frame(const glm::vec3& lo, const glm::vec3& hi, float aspect);
    void frameSphere(const glm::vec3& centre, float radius, float aspect);
};

}  // namespace mg
