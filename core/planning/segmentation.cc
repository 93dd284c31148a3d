// Region growing. One of the few files that include PCL.
#include "core/planning/segmentation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/conditional_euclidean_clustering.h>
#include <pcl/segmentation/region_growing.h>

namespace vantage {

std::vector<std::vector<int>> SegmentSurface(const SurfaceSamples& samples,
                                             const std::vector<int>& subset,
                                             double sample_spacing_m,
                                             const SegmentationOptions& options) {
  std::vector<std::vector<int>> clusters;
  if (subset.empty()) return clusters;
  std::vector<pcl::PointIndices> found;
  if (samples.oriented) {
    // Mesh samples: a triangle is planar, so it belongs to one segment as a whole. Grow
    // regions over a thinned set of representatives (one per triangle and coarse voxel),
    // then hand each triangle's samples the segment of its representatives.
    const double coarse = std::max(3.0 * sample_spacing_m, 0.3);
    const bool by_triangle = samples.triangle.size() == samples.size();
    std::vector<int> reps;
    std::map<std::tuple<int, int64_t, int64_t, int64_t>, int> seen;
    for (int i : subset) {
      const Eigen::Vector3d& p = samples.p_W[static_cast<size_t>(i)];
      const int tri = by_triangle ? samples.triangle[static_cast<size_t>(i)] : i;
      const auto key = std::make_tuple(tri, static_cast<int64_t>(std::floor(p.x() / coarse)),
                                       static_cast<int64_t>(std::floor(p.y() / coarse)),
                                       static_cast<int64_t>(std::floor(p.z() / coarse)));
      if (seen.emplace(key, i).second) reps.push_back(i);
    }
    if (!by_triangle) reps = subset;
    pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
    cloud->reserve(reps.size());
    for (int i : reps) {
      pcl::PointNormal pn;
      const Eigen::Vector3d& p = samples.p_W[static_cast<size_t>(i)];
      const Eigen::Vector3d& n = samples.n_W[static_cast<size_t>(i)];
      pn.x = float(p.x());
      pn.y = float(p.y());
      pn.z = float(p.z());
      pn.normal_x = float(n.x());
      pn.normal_y = float(n.y());
      pn.normal_z = float(n.z());
      cloud->push_back(pn);
    }
    const float cos_limit = float(std::cos(options.mesh_smoothness_rad));
    pcl::ConditionalEuclideanClustering<pcl::PointNormal> cec(false);
    cec.setInputCloud(cloud);
    cec.setConditionFunction([cos_limit](const pcl::PointNormal& a, const pcl::PointNormal& b,
                                         float /*squared_distance*/) {
      return a.normal_x * b.normal_x + a.normal_y * b.normal_y + a.normal_z * b.normal_z >=
             cos_limit;
    });
    // Representatives of one triangle are at most about two coarse cells apart.
    cec.setClusterTolerance(float(by_triangle ? 1.9 * coarse : 1.5 * sample_spacing_m));
    cec.setMinClusterSize(1);
    cec.setMaxClusterSize(std::numeric_limits<int>::max());
    std::vector<pcl::PointIndices> rep_clusters;
    cec.segment(rep_clusters);
    if (!by_triangle) {
      found = rep_clusters;
    } else {
      std::map<int, int> cluster_of_triangle;
      for (size_t c = 0; c < rep_clusters.size(); ++c)
        for (int local : rep_clusters[c].indices)
          cluster_of_triangle.emplace(
              samples.triangle[static_cast<size_t>(reps[static_cast<size_t>(local)])],
              static_cast<int>(c));
      found.resize(rep_clusters.size());
      for (size_t local = 0; local < subset.size(); ++local) {
        const int tri = samples.triangle[static_cast<size_t>(subset[local])];
        found[static_cast<size_t>(cluster_of_triangle.at(tri))].indices.push_back(
            static_cast<int>(local));
      }
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    for (int i : subset) {
      const Eigen::Vector3d& p = samples.p_W[static_cast<size_t>(i)];
      const Eigen::Vector3d& n = samples.n_W[static_cast<size_t>(i)];
      cloud->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
      pcl::Normal pn(float(n.x()), float(n.y()), float(n.z()));
      pn.curvature = samples.curvature.empty() ? 0.0f : samples.curvature[static_cast<size_t>(i)];
      normals->push_back(pn);
    }
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> rg;
    rg.setMinClusterSize(1);
    rg.setMaxClusterSize(std::numeric_limits<int>::max());
    rg.setSearchMethod(tree);
    rg.setNumberOfNeighbours(options.growth_neighbours);
    rg.setInputCloud(cloud);
    rg.setInputNormals(normals);
    rg.setSmoothModeFlag(true);
    rg.setSmoothnessThreshold(float(options.smoothness_rad));
    rg.setCurvatureTestFlag(true);
    rg.setCurvatureThreshold(float(options.curvature_threshold));
    rg.extract(found);
  }
  clusters.reserve(found.size());
  for (const auto& f : found) {
    std::vector<int> c;
    c.reserve(f.indices.size());
    for (int local : f.indices) c.push_back(subset[static_cast<size_t>(local)]);
    std::sort(c.begin(), c.end());
    clusters.push_back(std::move(c));
  }
  // Points RegionGrowing leaves out (isolated) become singleton clusters so that every
  // target sample belongs to some segment.
  std::vector<uint8_t> used(samples.size(), 0);
  for (const auto& c : clusters)
    for (int i : c) used[static_cast<size_t>(i)] = 1;
  for (int i : subset)
    if (!used[static_cast<size_t>(i)]) clusters.push_back({i});
  std::sort(clusters.begin(), clusters.end(),
            [](const std::vector<int>& a, const std::vector<int>& b) { return a[0] < b[0]; });
  return clusters;
}

}  // namespace vantage
