#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::preprocess {

void setDeskew(shaders::glsl::ProjectParams& p, const Deskew& d) {
  p.deskew_v = {static_cast<float>(d.translation_m.x()), static_cast<float>(d.translation_m.y()),
                static_cast<float>(d.translation_m.z()), d.enabled ? 1.0f : 0.0f};
  p.deskew_w = {static_cast<float>(d.rotation_rad.x()), static_cast<float>(d.rotation_rad.y()),
                static_cast<float>(d.rotation_rad.z()), 0.0f};
}

}  // namespace suma::preprocess
