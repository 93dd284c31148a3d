#include "formats/picture_files.h"

#include "core/common/errors.h"
#include "core/common/status.h"
#include "formats/atomic_file.h"

namespace vantage {
namespace {

void CheckOptions(const RenderOptions& options, const std::string& path) {
  const Status st = options.Validate();
  if (!st.ok()) throw InputError(path, "render options: " + st.message());
}

}  // namespace

void WriteTopDownPng(const std::string& path, const RenderScene& scene,
                     const RenderOptions& options) {
  CheckOptions(options, path);
  const std::string bytes = EncodePng(RenderTopDown(scene, options));
  if (bytes.empty()) throw InputError(path, "the PNG encoder failed (out of memory?)");
  WriteFileAtomically(path, bytes);
}

void WriteTopDownSvg(const std::string& path, const RenderScene& scene,
                     const RenderOptions& options) {
  CheckOptions(options, path);
  WriteFileAtomically(path, RenderTopDownSvg(scene, options));
}

void WriteCoveragePly(const std::string& path, const std::vector<CoverageSample>& samples,
                      const std::vector<SampleState>& states) {
  WriteFileAtomically(path, CoveragePly(samples, states));
}

}  // namespace vantage
