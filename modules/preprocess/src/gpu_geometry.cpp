#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::preprocess {

float deskewModeValue(Deskew::Mode m) {
  switch (m) {
    case Deskew::Mode::Azimuth:
      return static_cast<float>(SUMA_DESKEW_AZIMUTH);
    case Deskew::Mode::Times:
      return static_cast<float>(SUMA_DESKEW_TIMES);
    case Deskew::Mode::Off:
      break;
  }
  return static_cast<float>(SUMA_DESKEW_OFF);
}

void setDeskew(shaders::glsl::ProjectParams& p, const Deskew& d) {
  p.deskew_v = {static_cast<float>(d.translation_m.x()), static_cast<float>(d.translation_m.y()),
                static_cast<float>(d.translation_m.z()), deskewModeValue(d.mode)};
  p.deskew_w = {static_cast<float>(d.rotation_rad.x()), static_cast<float>(d.rotation_rad.y()),
                static_cast<float>(d.rotation_rad.z()), static_cast<float>(1.0 / d.interval_s)};
}

}  // namespace suma::preprocess
