#include "core/planning/segmentation.h"

#include <algorithm>
#include <numeric>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "tests/planning/test_worlds.h"

namespace vantage {
namespace {

// A 3 m long, 0.1 m thick, 2 m high wall, sampled every 0.1 m: six flat faces.
SurfaceSamples ThinWall() {
  ReferenceSurface mesh;
  testing::AddBox(&mesh, {0, 0, 0}, {3, 0.1, 2});
  return SampleMesh(mesh, 0.1);
}

std::vector<int> All(const SurfaceSamples& s) {
  std::vector<int> all(s.size());
  std::iota(all.begin(), all.end(), 0);
  return all;
}

TEST(SegmentationTest, EveryFaceOfAThinWallIsItsOwnSegment) {
  const SurfaceSamples samples = ThinWall();
  ASSERT_TRUE(samples.oriented);
  SegmentationOptions options;
  options.min_segment_samples = 1;
  const auto clusters = SegmentSurface(samples, All(samples), 0.1, options);
  ASSERT_EQ(clusters.size(), 6u);
  std::set<int> seen;
  for (const auto& c : clusters) {
    ASSERT_FALSE(c.empty());
    EXPECT_TRUE(std::is_sorted(c.begin(), c.end()));
    // One face: one normal. The two 3 x 2 m faces, 0.1 m apart, face opposite ways and must
    // not merge.
    for (int i : c) {
      EXPECT_LT((samples.n_W[i] - samples.n_W[c.front()]).norm(), 1e-9);
      EXPECT_TRUE(seen.insert(i).second) << "sample " << i << " in two segments";
    }
  }
  EXPECT_EQ(seen.size(), samples.size());
  for (size_t k = 1; k < clusters.size(); ++k) {
    EXPECT_LT(clusters[k - 1].front(), clusters[k].front());  // Ordered by smallest index.
  }
}

TEST(SegmentationTest, OnlyTheSubsetTakesPartAndTheResultRepeats) {
  const SurfaceSamples samples = ThinWall();
  std::vector<int> front;  // The face at y = 0, normal -y.
  for (int i = 0; i < static_cast<int>(samples.size()); ++i) {
    if (samples.n_W[i].y() < -0.5) front.push_back(i);
  }
  ASSERT_GT(front.size(), 100u);
  const auto a = SegmentSurface(samples, front, 0.1, SegmentationOptions());
  const auto b = SegmentSurface(samples, front, 0.1, SegmentationOptions());
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0], front);
  EXPECT_EQ(a, b);
}

TEST(SegmentationTest, AnUnorientedFlatCloudIsOneSegmentWhateverTheNormalSigns) {
  // A cloud's normals have arbitrary signs: a flat wall must still grow into one patch.
  SurfaceSamples samples;
  for (int i = 0; i <= 30; ++i) {
    for (int k = 0; k <= 20; ++k) {
      samples.p_W.emplace_back(0.1 * i, 0.0, 0.1 * k);
      samples.n_W.emplace_back(0.0, (i + k) % 2 == 0 ? 1.0 : -1.0, 0.0);
      samples.area_m2.push_back(0.01);
      samples.curvature.push_back(0.0f);
    }
  }
  samples.oriented = false;
  const auto clusters = SegmentSurface(samples, All(samples), 0.1, SegmentationOptions());
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(clusters[0].size(), samples.size());
}

}  // namespace
}  // namespace vantage
