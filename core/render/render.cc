// The renderer: its options. The pictures are drawn in render_png.cc and render_svg.cc.
#include "core/render/render.h"

#include <cmath>

namespace vantage {

Status RenderOptions::Validate() const {
  if (!(pixels_per_m > 0.0) || !std::isfinite(pixels_per_m)) {
    return Status::InvalidArgument("pixels_per_m must be positive");
  }
  if (max_image_px < 64 || max_image_px > 20000) {
    return Status::InvalidArgument("max_image_px must be between 64 and 20000");
  }
  if (!(margin_m >= 0.0) || !std::isfinite(margin_m)) {
    return Status::InvalidArgument("margin_m must be finite and >= 0");
  }
  if (!(heat_cell_m > 0.0) || !std::isfinite(heat_cell_m)) {
    return Status::InvalidArgument("heat_cell_m must be positive");
  }
  if (!(thin_face_m >= 0.0) || !std::isfinite(thin_face_m)) {
    return Status::InvalidArgument("thin_face_m must be finite and >= 0");
  }
  if (!(band_max_z_m >= band_min_z_m)) {
    return Status::InvalidArgument("band_max_z_m must be >= band_min_z_m");
  }
  return Status::Ok();
}

}  // namespace vantage
