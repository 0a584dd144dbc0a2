#include "render/camera.h"

namespace shadelab {

CameraMatrices cameraMatrices(const Camera& camera, float aspect)
{
  CameraMatrices m;
  m.worldToCamera = glm::inverse(camera.cameraToWorld);
  m.position = glm::vec3(camera.cameraToWorld[3]);
  m.forward = glm::normalize(-glm::vec3(camera.cameraToWorld[2]));
  const float n = camera.znear;
  glm::mat4 p(0.0f);
  if (camera.type == Camera::Type::Perspective) {
    const float f = 1.0f / std::tan(camera.yfov * 0.5f);
    p[0][0] = f / aspect;
    p[1][1] = -f;  // Vulkan's y points down
    p[2][3] = -1.0f;
    if (camera.zfar) {
      const float far = *camera.zfar;
      p[2][2] = far / (n - far);
      p[3][2] = n * far / (n - far);
    } else {  // infinite far plane
      p[2][2] = -1.0f;
      p[3][2] = -n;
    }
  } else {
    m.perspective = false;
    const float far = camera.zfar.value_or(1000.0f);
    const float ymag = camera.ymag, xmag = camera.ymag * aspect;
    p[0][0] = 1.0f / xmag;
    p[1][1] = -1.0f / ymag;
    p[2][2] = 1.0f / (n - far);
    p[3][2] = n / (n - far);
    p[3][3] = 1.0f;
  }
  m.projection = p;
  m.worldToClip = p * m.worldToCamera;
  return m;
}

}  // namespace shadelab
