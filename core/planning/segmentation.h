#pragma once

#include <vector>

#include "core/planning/planner_options.h"
#include "core/planning/reference_surface.h"

namespace vantage {

/// Groups surface samples into smooth patches. Oriented samples (meshes) are grown with PCL's
/// conditional Euclidean clustering on the signed normal angle, so the two faces of a thin
/// wall never merge; unoriented samples (clouds) use PCL RegionGrowing on normals and
/// curvature. Only the samples listed in `subset` take part. Returns clusters of sample
/// indices, each sorted, ordered by their smallest index (deterministic).
std::vector<std::vector<int>> SegmentSurface(const SurfaceSamples& samples,
                                             const std::vector<int>& subset,
                                             double sample_spacing_m,
                                             const SegmentationOptions& options);

}  // namespace vantage
