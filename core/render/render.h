#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/mission.h"
#include "core/common/status.h"
#include "core/sim/coverage.h"
#include "core/sim/world.h"

namespace vantage {

/// A camera pose drawn as a dot with a heading arrow.
struct RenderViewpoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

/// Two missions overlaid for review (`vantage render --diff`): viewpoints drawn by what changed
/// between them, the old legs faint under the new ones, and legend lines with the changes.
struct RenderMissionDiff {
  std::vector<RenderViewpoint> unchanged;  ///< Grey.
  std::vector<RenderViewpoint> removed;    ///< Red: in the old mission only.
  std::vector<RenderViewpoint> added;      ///< Green: in the new mission only.
  /// Orange arrow from the old pose (hollow) to the new one.
  std::vector<std::pair<RenderViewpoint, RenderViewpoint>> moved;
  std::vector<Eigen::Vector3d> old_path_W;  ///< Light grey, dashed.
  /// Short legend lines (about 24 characters fit), e.g. "PATH 52.5 -> 56.1 M".
  std::vector<std::string> notes;

  bool empty() const {
    return unchanged.empty() && removed.empty() && added.empty() && moved.empty() &&
           old_path_W.empty() && notes.empty();
  }
};

/// What a top-down picture shows. Every part is optional; empty parts are left out of the
/// picture and of its legend.
struct RenderScene {
  std::string title;
  /// Reference map triangles [m, W]. Only triangles reaching into the height band of
  /// RenderOptions, or thinner than its thin_face_m, are drawn (so a tunnel's floor and roof do
  /// not hide its inside).
  std::vector<Eigen::Vector3d> map_vertices_W;
  std::vector<Eigen::Vector3i> map_triangles;
  std::vector<OrientedBox> static_boxes;
  /// Drawn as their waypoint tracks, with the box footprint at w0.
  std::vector<MovingBox> moving_boxes;
  std::vector<Eigen::Vector3d> planned_path_W;
  std::vector<Eigen::Vector3d> flown_path_W;
  std::vector<RenderViewpoint> viewpoints;
  /// Coverage heat map: the samples and their states (same length), binned into cells.
  std::vector<CoverageSample> samples;
  std::vector<SampleState> sample_states;
  bool has_start = false;
  Eigen::Vector3d start_W = Eigen::Vector3d::Zero();
  /// Mission review layers (drawn over the planned path, under the start).
  RenderMissionDiff diff;
};

struct RenderOptions {
  /// Preferred scale [px/m]; reduced when the picture would exceed max_image_px. Default 40.
  double pixels_per_m = 40.0;
  /// Largest width or height of the picture [px]. Default 2000.
  int max_image_px = 2000;
  /// Free border around the content [m]. Default 1 m.
  double margin_m = 1.0;
  /// Heat-map cell edge [m]. Default 0.5 m.
  double heat_cell_m = 0.5;
  /// Height band [m] whose map triangles are drawn. Defaults 0.1 m .. 2.5 m.
  double band_min_z_m = 0.1;
  double band_max_z_m = 2.5;
  /// Faces narrower than this (the triangle's smallest height) are drawn at any height, so the
  /// tops of thin walls fill the wall's footprint [m]. Default 0.6 m.
  double thin_face_m = 0.6;

  Status Validate() const;
};

/// An 8-bit RGB raster, row 0 at the top (north, +y, is up; east, +x, is right).
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  ///< width * height * 3 bytes.
};

/// Draws the scene: coverage heat map, map, static boxes, moving-obstacle tracks, planned path,
/// viewpoints with yaw arrows, flown path, start, plus title, legend, scale bar and north arrow.
/// Deterministic.
RgbImage RenderTopDown(const RenderScene& scene, const RenderOptions& options = {});

/// PNG bytes (8-bit RGB, no timestamps or text chunks) of an image.
std::string EncodePng(const RgbImage& image);

/// The same picture as SVG text (vector: one element per triangle, box, path and cell).
std::string RenderTopDownSvg(const RenderScene& scene, const RenderOptions& options = {});

/// ASCII PLY of the samples coloured by state: covered green, uncovered red, excluded (inside
/// or flush behind an unforeseen box) blue, not a target grey; with normals and a `state`
/// property (0 not target, 1 excluded, 2 uncovered, 3 covered).
std::string CoveragePly(const std::vector<CoverageSample>& samples,
                        const std::vector<SampleState>& states);

/// A scene for a mission alone (for `vantage render`): the map, the viewpoints with yaw arrows
/// and the legs as the planned path.
RenderScene SceneFromMission(const Mission& mission, const std::vector<Eigen::Vector3d>& vertices_W,
                             const std::vector<Eigen::Vector3i>& triangles);

}  // namespace vantage
