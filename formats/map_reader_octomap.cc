// The OctoMap reader (.bt, .ot): OctoMap's own readers behind checks of what they consume.
#include <array>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <sstream>

#include <octomap/AbstractOcTree.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <octomap/OcTreeStamped.h>

#include "core/common/errors.h"
#include "formats/internal/raw_map.h"

namespace vantage {
namespace map_internal {
namespace {

/// Captures what is written to std::cerr for its lifetime (OctoMap reports there).
class CerrCapture {
 public:
  CerrCapture() : previous_(std::cerr.rdbuf(captured_.rdbuf())) {}
  ~CerrCapture() { std::cerr.rdbuf(previous_); }
  CerrCapture(const CerrCapture&) = delete;
  CerrCapture& operator=(const CerrCapture&) = delete;
  std::string text() const { return captured_.str(); }

 private:
  std::ostringstream captured_;
  std::streambuf* previous_;
};

template <typename Tree>
void CollectOccupiedVoxels(const std::string& path, const Tree& tree, int64_t max_points,
                           RawMap* raw) {
  const unsigned max_depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const unsigned depth = it.getDepth();
    const unsigned levels_up = max_depth - depth;
    const int64_t per_axis = int64_t{1} << levels_up;
    if (static_cast<int64_t>(raw->points.size()) + per_axis * per_axis * per_axis > max_points) {
      throw InputError(path, "the occupied voxels expand to more than max_points = " +
                                 std::to_string(max_points) +
                                 " resolution-sized voxels; use a coarser OctoMap or raise "
                                 "the limit");
    }
    // A leaf at depth d covers 2^(max_depth - d) keys per axis, starting at its key with the
    // low bits cleared. Voxel centres come from keys, so they are exact multiples of the
    // resolution offset by half a voxel, independent of float rounding.
    const octomap::OcTreeKey key = it.getKey();
    std::array<int64_t, 3> first;
    for (int axis = 0; axis < 3; ++axis) {
      first[axis] = levels_up == 0 ? key[axis] : (key[axis] >> levels_up) << levels_up;
    }
    for (int64_t i = 0; i < per_axis; ++i) {
      for (int64_t j = 0; j < per_axis; ++j) {
        for (int64_t k = 0; k < per_axis; ++k) {
          raw->points.emplace_back(tree.keyToCoord(static_cast<octomap::key_type>(first[0] + i)),
                                   tree.keyToCoord(static_cast<octomap::key_type>(first[1] + j)),
                                   tree.keyToCoord(static_cast<octomap::key_type>(first[2] + k)));
        }
      }
    }
  }
}

}  // namespace

RawMap ReadOctomap(const std::string& path, const std::string& extension, int64_t max_points) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file; check that it is readable");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t file_bytes = content.size();
  // OctoMap's readers do not check for the end of the data. Zero padding makes a truncated
  // file end its recursion at once; reading past the real end is then detected below.
  content.append(size_t{1} << 16, '\0');
  std::istringstream stream(content, std::ios::in | std::ios::binary);

  RawMap raw;
  raw.kind = MapKind::kOccupancy;
  std::unique_ptr<octomap::AbstractOcTree> tree;
  std::string octomap_messages;
  bool ok = false;
  {
    CerrCapture capture;
    if (extension == ".bt") {
      auto octree = std::make_unique<octomap::OcTree>(0.1);
      ok = octree->readBinary(stream);
      tree = std::move(octree);
    } else {
      tree.reset(octomap::AbstractOcTree::read(stream));
      ok = tree != nullptr;
    }
    octomap_messages = capture.text();
  }
  const std::streamoff consumed = stream.tellg();
  if (!ok || consumed < 0 || static_cast<size_t>(consumed) > file_bytes) {
    std::string detail;
    if (!octomap_messages.empty()) {
      std::string first_line = octomap_messages.substr(0, octomap_messages.find('\n'));
      detail = " (OctoMap: " + first_line + ")";
    }
    throw InputError(path,
                     "OctoMap could not read this " + extension.substr(1) +
                         " file: it is not an OctoMap, its header is malformed or the data is "
                         "truncated" +
                         detail + "; save the map again with OctoMap");
  }
  if (const auto* octree = dynamic_cast<const octomap::OcTree*>(tree.get())) {
    CollectOccupiedVoxels(path, *octree, max_points, &raw);
  } else if (const auto* color = dynamic_cast<const octomap::ColorOcTree*>(tree.get())) {
    CollectOccupiedVoxels(path, *color, max_points, &raw);
  } else if (const auto* stamped = dynamic_cast<const octomap::OcTreeStamped*>(tree.get())) {
    CollectOccupiedVoxels(path, *stamped, max_points, &raw);
  } else {
    throw InputError(path, "the OctoMap tree type \"" + tree->getTreeType() +
                               "\" has no occupancy; save an OcTree, ColorOcTree or "
                               "OcTreeStamped");
  }
  raw.voxel_size_m = tree->getResolution();
  return raw;
}

}  // namespace map_internal
}  // namespace vantage
