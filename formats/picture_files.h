#pragma once

#include <string>
#include <vector>

#include "core/render/render.h"
#include "core/sim/coverage.h"

namespace vantage {

/// The renderer's pictures as files, written atomically (a temporary file, then a rename), so
/// that a failed write leaves an earlier file as it was. Throw InputError(path, ...) when the
/// options are invalid, the PNG encoder fails or the folder is not writable.
void WriteTopDownPng(const std::string& path, const RenderScene& scene,
                     const RenderOptions& options = {});
void WriteTopDownSvg(const std::string& path, const RenderScene& scene,
                     const RenderOptions& options = {});
void WriteCoveragePly(const std::string& path, const std::vector<CoverageSample>& samples,
                      const std::vector<SampleState>& states);

}  // namespace vantage
