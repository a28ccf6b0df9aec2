#pragma once
// Agreement between two range images (GPU pass vs CPU reference), used by tests and `--check`.
#include <cstddef>
#include <string>

#include "suma/core/range_image.hpp"

namespace suma::preprocess {

struct ImageAgreement {
  std::size_t valid_a = 0, valid_b = 0;  ///< pixels with a point
  std::size_t same_index = 0;            ///< both valid, same winning point
  std::size_t different_index = 0;       ///< both valid, different winners
  std::size_t only_one = 0;              ///< valid in one image only
  float max_vertex_error_m = 0.0f;       ///< over same_index pixels (xyz)
  float max_range_rel_error = 0.0f;      ///< over same_index pixels
  /// Normals compared where the pixel and both neighbours have the same winners in both images
  /// (identical inputs to the cross product).
  std::size_t normals_compared = 0;
  std::size_t normal_validity_differs = 0;
  float max_normal_angle_deg = 0.0f;

  /// same_index / max(valid_a, valid_b); 1 for two empty images.
  double indexAgreement() const;
  std::string summary() const;
};

ImageAgreement compareImages(const RangeImage& a, const RangeImage& b);

}  // namespace suma::preprocess
