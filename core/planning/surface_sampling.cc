// Surface sampling and the k-d tree wrapper. One of the few files that include PCL.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include <pcl/features/normal_3d_omp.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "core/planning/reference_surface.h"

namespace vantage {

SurfaceSamples SampleMesh(const ReferenceSurface& mesh, double spacing_m) {
  SurfaceSamples out;
  out.oriented = true;
  for (size_t ti = 0; ti < mesh.triangles.size(); ++ti) {
    const Eigen::Vector3i& t = mesh.triangles[ti];
    const Eigen::Vector3d* v[3] = {&mesh.points_W[static_cast<size_t>(t[0])],
                                   &mesh.points_W[static_cast<size_t>(t[1])],
                                   &mesh.points_W[static_cast<size_t>(t[2])]};
    const Eigen::Vector3d cross = (*v[1] - *v[0]).cross(*v[2] - *v[0]);
    const double area = 0.5 * cross.norm();
    if (!(area > 1e-12)) continue;
    const Eigen::Vector3d n = cross.normalized();
    // Origin at the vertex opposite the longest edge, so that the two edges spanning the
    // sampling grid are the short ones (for the two halves of a rectangle: its sides).
    int o = 0;
    double longest = -1.0;
    for (int i = 0; i < 3; ++i) {
      const double len = (*v[(i + 1) % 3] - *v[(i + 2) % 3]).norm();
      if (len > longest) {
        longest = len;
        o = i;
      }
    }
    const Eigen::Vector3d& a = *v[o];
    const Eigen::Vector3d e1 = *v[(o + 1) % 3] - a;
    const Eigen::Vector3d e2 = *v[(o + 2) % 3] - a;
    const int n1 = std::max(1, static_cast<int>(std::ceil(e1.norm() / spacing_m)));
    const int n2 = std::max(1, static_cast<int>(std::ceil(e2.norm() / spacing_m)));
    const size_t first = out.p_W.size();
    for (int i = 0; i < n1; ++i) {
      const double u = (i + 0.5) / n1;
      for (int j = 0; j < n2; ++j) {
        const double w = (j + 0.5) / n2;
        if (u + w > 1.0) break;
        out.p_W.push_back(a + u * e1 + w * e2);
      }
    }
    if (out.p_W.size() == first) out.p_W.push_back(a + (e1 + e2) / 3.0);  // tiny triangle
    const size_t count = out.p_W.size() - first;
    out.n_W.insert(out.n_W.end(), count, n);
    out.area_m2.insert(out.area_m2.end(), count, area / double(count));
    out.triangle.insert(out.triangle.end(), count, static_cast<int>(ti));
  }
  return out;
}

SurfaceSamples SampleCloud(const ReferenceSurface& cloud, double spacing_m, int normal_neighbours) {
  SurfaceSamples out;
  out.oriented = false;
  // Deterministic voxel downsampling: the centroid of the points in each occupied voxel,
  // voxels in lexicographic order. (pcl::VoxelGrid overflows its index on large extents.)
  struct Acc {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
    int count = 0;
  };
  std::map<std::tuple<int64_t, int64_t, int64_t>, Acc> voxels;
  const bool has_normals = cloud.normals_W.size() == cloud.points_W.size();
  for (size_t i = 0; i < cloud.points_W.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points_W[i];
    const auto key = std::make_tuple(static_cast<int64_t>(std::floor(p.x() / spacing_m)),
                                     static_cast<int64_t>(std::floor(p.y() / spacing_m)),
                                     static_cast<int64_t>(std::floor(p.z() / spacing_m)));
    Acc& acc = voxels[key];
    acc.sum += p;
    if (has_normals) acc.normal_sum += cloud.normals_W[i];
    ++acc.count;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
  pc->reserve(voxels.size());
  for (const auto& [key, acc] : voxels) {
    const Eigen::Vector3d c = acc.sum / acc.count;
    out.p_W.push_back(c);
    pc->push_back(pcl::PointXYZ(float(c.x()), float(c.y()), float(c.z())));
    if (has_normals && acc.normal_sum.norm() > 1e-9) out.n_W.push_back(acc.normal_sum.normalized());
  }
  out.area_m2.assign(out.p_W.size(), spacing_m * spacing_m);
  if (out.n_W.size() == out.p_W.size()) return out;
  out.n_W.clear();
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(2);
  ne.setInputCloud(pc);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  ne.setSearchMethod(tree);
  ne.setKSearch(std::min<int>(normal_neighbours, static_cast<int>(pc->size())));
  // Orient towards +z-ish arbitrary viewpoint far away; the planner decides the real side.
  ne.setViewPoint(0.0f, 0.0f, 1e6f);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  out.n_W.reserve(out.p_W.size());
  out.curvature.reserve(out.p_W.size());
  for (const auto& n : normals.points) {
    out.curvature.push_back(std::isfinite(n.curvature) ? n.curvature : 1.0f);
    Eigen::Vector3d v(n.normal_x, n.normal_y, n.normal_z);
    if (!v.allFinite() || v.norm() < 1e-9) v = Eigen::Vector3d::UnitZ();
    out.n_W.push_back(v.normalized());
  }
  return out;
}

struct PointIndex::Impl {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ> tree{/*sorted=*/false};
};

PointIndex::PointIndex(const std::vector<Eigen::Vector3d>& points_W) : impl_(new Impl) {
  impl_->cloud->reserve(points_W.size());
  for (const auto& p : points_W)
    impl_->cloud->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  if (!impl_->cloud->empty()) impl_->tree.setInputCloud(impl_->cloud);
}

PointIndex::~PointIndex() = default;

double PointIndex::NearestDistance(const Eigen::Vector3d& q_W) const {
  if (impl_->cloud->empty()) return std::numeric_limits<double>::infinity();
  std::vector<int> idx(1);
  std::vector<float> sq(1);
  const pcl::PointXYZ q(float(q_W.x()), float(q_W.y()), float(q_W.z()));
  if (impl_->tree.nearestKSearch(q, 1, idx, sq) < 1) return std::numeric_limits<double>::infinity();
  return std::sqrt(double(sq[0]));
}

std::vector<int> PointIndex::WithinRadius(const Eigen::Vector3d& q_W, double radius_m) const {
  std::vector<int> idx;
  if (impl_->cloud->empty()) return idx;
  std::vector<float> sq;
  const pcl::PointXYZ q(float(q_W.x()), float(q_W.y()), float(q_W.z()));
  impl_->tree.radiusSearch(q, radius_m, idx, sq);
  std::sort(idx.begin(), idx.end());
  return idx;
}

}  // namespace vantage
