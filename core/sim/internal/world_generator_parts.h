#pragma once

// The world generator's private building blocks, shared by its source files
// (world_generator*.cc): the random draws, rectangle geometry, the clearance field, the
// reachability grid and the draft a kind fills in. Not part of the library's interface.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/common/angles.h"
#include "core/sim/world_generator.h"

namespace vantage {
namespace worldgen_internal {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
using Rect = FloorPlan::Rect;
using Circle = FloorPlan::Circle;
using Region = FloorPlan::Region;

// Person footprint: a square of 0.5 m, checked as the circle around it (conservative).
inline constexpr double kPersonSide = 0.5;
inline const double kPersonRadius = 0.5 * kPersonSide * std::sqrt(2.0);
// Clearances of the sanity checks beyond the shapes themselves [m].
inline constexpr double kPersonMargin = 0.03;
inline constexpr double kBoxWallGap = 0.01;
inline constexpr double kBoxBoxGap = 0.05;
// Free area a box may cut off from the start in a region (a pocket behind a box in a corner)
// and in a passage region at the passage width [m^2].
inline constexpr double kPocketArea = 1.0;
inline constexpr double kPassagePocketArea = 0.25;
// Tries per box or person within one draw before the draw fails.
inline constexpr int kItemTries = 40;
// Every room's door to the corridor is at least this wide [m]: the planner's default clearance
// (0.3 m radius + 0.2 m margin) on its 0.2 m grid needs about 1.1 m. Doors between rooms are
// drawn from 0.9 m.
inline constexpr double kMainDoorMin = 1.2;
// Largest hall floor [m^2], for the same reason (every column adds about ten viewpoints).
inline constexpr double kMaxHallArea = 450.0;
// Largest office floor [m^2]: keeps missions near 100-400 viewpoints with default options.
inline constexpr double kMaxOfficeArea = 380.0;

// ---------------------------------------------------------------------------------------------
// Portable random draws: the engine is specified by the standard, the conversions are ours
// (std::uniform_real_distribution differs between standard libraries).

class Draw {
 public:
  explicit Draw(uint64_t seed) : rng_(seed) {}
  /// Uniform in [0, 1), 53 bits.
  double Unit() { return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0); }
  /// Uniform in [lo, hi), rounded to millimetres (tidy files, exact re-reading).
  double Real(double lo, double hi) { return Mm(lo + (hi - lo) * Unit()); }
  /// Uniform in [lo, hi] (integers).
  int Int(int lo, int hi) {
    const int n = hi - lo + 1;
    return lo + std::min(n - 1, static_cast<int>(Unit() * n));
  }
  bool Chance(double p) { return Unit() < p; }
  /// Index drawn with the given weights (at least one positive).
  int Pick(const std::vector<double>& weights) {
    double total = 0.0;
    for (double w : weights) total += w;
    double u = Unit() * total;
    for (size_t i = 0; i < weights.size(); ++i) {
      if (u < weights[i]) return static_cast<int>(i);
      u -= weights[i];
    }
    return static_cast<int>(weights.size()) - 1;
  }
  static double Mm(double v) {
    const double r = std::round(v * 1000.0) / 1000.0;
    return r == 0.0 ? 0.0 : r;
  }

 private:
  std::mt19937_64 rng_;
};

inline uint64_t SplitMix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline uint64_t SubSeed(WorldKind kind, uint64_t seed, int attempt) {
  return SplitMix(SplitMix(seed * 4 + static_cast<uint64_t>(kind)) +
                  static_cast<uint64_t>(attempt));
}

inline std::string Fmt(double v, int decimals = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v == 0.0 ? 0.0 : v);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// 2-D geometry

inline Eigen::Vector2d ToRect(const Rect& r, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - r.center_W;
  if (r.yaw_rad == 0.0) return d;  // walls: no trigonometry per query
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  return Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
}

inline double RectDistance(const Rect& r, const Eigen::Vector2d& p) {
  return (ToRect(r, p).cwiseAbs() - r.half_m).cwiseMax(0.0).norm();
}

inline std::array<Eigen::Vector2d, 4> Corners(const Rect& r) {
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  const Eigen::Vector2d u(c, s), v(-s, c);
  return {r.center_W - r.half_m.x() * u - r.half_m.y() * v,
          r.center_W + r.half_m.x() * u - r.half_m.y() * v,
          r.center_W + r.half_m.x() * u + r.half_m.y() * v,
          r.center_W - r.half_m.x() * u + r.half_m.y() * v};
}

// Separating axis test of two rectangles.
inline bool RectsOverlap(const Rect& a, const Rect& b) {
  const auto ca = Corners(a), cb = Corners(b);
  for (const Rect* r : {&a, &b}) {
    const double c = std::cos(r->yaw_rad), s = std::sin(r->yaw_rad);
    for (const Eigen::Vector2d& axis : {Eigen::Vector2d(c, s), Eigen::Vector2d(-s, c)}) {
      double amin = kInf, amax = -kInf, bmin = kInf, bmax = -kInf;
      for (int k = 0; k < 4; ++k) {
        amin = std::min(amin, ca[k].dot(axis));
        amax = std::max(amax, ca[k].dot(axis));
        bmin = std::min(bmin, cb[k].dot(axis));
        bmax = std::max(bmax, cb[k].dot(axis));
      }
      if (amax < bmin || bmax < amin) return false;
    }
  }
  return true;
}

// Distance between two rectangles, -1 when they overlap. For disjoint convex polygons the
// closest pair includes a corner of one of them.
inline double RectRectDistance(const Rect& a, const Rect& b) {
  if (RectsOverlap(a, b)) return -1.0;
  double best = kInf;
  for (const Eigen::Vector2d& p : Corners(a)) best = std::min(best, RectDistance(b, p));
  for (const Eigen::Vector2d& p : Corners(b)) best = std::min(best, RectDistance(a, p));
  return best;
}

inline Rect AlignedRect(double x0, double y0, double x1, double y1) {
  Rect r;
  r.center_W = Eigen::Vector2d(0.5 * (x0 + x1), 0.5 * (y0 + y1));
  r.half_m = Eigen::Vector2d(0.5 * std::abs(x1 - x0), 0.5 * std::abs(y1 - y0));
  return r;
}

inline Rect RectOf(const OrientedBox& b) {
  Rect r;
  r.center_W = b.center_W.head<2>();
  r.half_m = 0.5 * b.size_m.head<2>();
  r.yaw_rad = b.yaw_rad;
  return r;
}

inline OrientedBox BoxOf(const Rect& r, double height_m) {
  OrientedBox b;
  b.center_W =
      Eigen::Vector3d(Draw::Mm(r.center_W.x()), Draw::Mm(r.center_W.y()), Draw::Mm(0.5 * height_m));
  b.size_m = Eigen::Vector3d(Draw::Mm(2.0 * r.half_m.x()), Draw::Mm(2.0 * r.half_m.y()),
                             Draw::Mm(height_m));
  b.yaw_rad = std::round(r.yaw_rad * 1e4) / 1e4;
  return b;
}

// ---------------------------------------------------------------------------------------------
// Horizontal clearance to walls, columns, tunnel walls and boxes, with buckets so that a query
// looks at the few items near it. Values are capped at `reach_m`.

class ClearanceField {
 public:
  ClearanceField(const FloorPlan& plan, const std::vector<Rect>& boxes, double reach_m)
      : plan_(plan), boxes_(boxes), reach_(reach_m) {
    lo_ = plan.min_W - Eigen::Vector2d::Constant(reach_m + 1.0);
    const Eigen::Vector2d hi = plan.max_W + Eigen::Vector2d::Constant(reach_m + 1.0);
    nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo_.x()) / kBucket)));
    ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo_.y()) / kBucket)));
    buckets_.assign(static_cast<size_t>(nx_) * ny_, {});
    auto add = [&](int type, int index, Eigen::Vector2d a, Eigen::Vector2d b) {
      a -= Eigen::Vector2d::Constant(reach_m);
      b += Eigen::Vector2d::Constant(reach_m);
      const int i0 = std::clamp(static_cast<int>((a.x() - lo_.x()) / kBucket), 0, nx_ - 1);
      const int i1 = std::clamp(static_cast<int>((b.x() - lo_.x()) / kBucket), 0, nx_ - 1);
      const int j0 = std::clamp(static_cast<int>((a.y() - lo_.y()) / kBucket), 0, ny_ - 1);
      const int j1 = std::clamp(static_cast<int>((b.y() - lo_.y()) / kBucket), 0, ny_ - 1);
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i)
          buckets_[static_cast<size_t>(j) * nx_ + i].push_back({type, index});
      }
    };
    auto add_rect = [&](int type, int index, const Rect& r) {
      const double e = r.half_m.norm();
      add(type, index, r.center_W - Eigen::Vector2d::Constant(e),
          r.center_W + Eigen::Vector2d::Constant(e));
    };
    for (size_t i = 0; i < plan.walls.size(); ++i)
      add_rect(kWall, static_cast<int>(i), plan.walls[i]);
    for (size_t i = 0; i < boxes.size(); ++i) add_rect(kBox, static_cast<int>(i), boxes[i]);
    for (size_t i = 0; i < plan.columns.size(); ++i) {
      const Circle& c = plan.columns[i];
      add(kColumn, static_cast<int>(i), c.center_W - Eigen::Vector2d::Constant(c.radius_m),
          c.center_W + Eigen::Vector2d::Constant(c.radius_m));
    }
    const auto& axis = plan.tunnel_axis_W;
    double s = 0.0;
    for (size_t i = 0; i + 1 < axis.size(); ++i) {
      seg_s_.push_back(s);
      s += (axis[i + 1] - axis[i]).norm();
      const Eigen::Vector2d e = Eigen::Vector2d::Constant(plan.tunnel_half_width_m + 0.5);
      add(kSegment, static_cast<int>(i), axis[i].cwiseMin(axis[i + 1]) - e,
          axis[i].cwiseMax(axis[i + 1]) + e);
    }
    length_ = s;
  }

  /// Horizontal clearance at p [m], capped at reach_m; <= 0 inside an obstacle or outside the
  /// tunnel. Boxes count only with `with_boxes`.
  double At(const Eigen::Vector2d& p, bool with_boxes = true) const {
    double best = reach_;
    const int i = static_cast<int>((p.x() - lo_.x()) / kBucket);
    const int j = static_cast<int>((p.y() - lo_.y()) / kBucket);
    const bool tunnel = plan_.tunnel_axis_W.size() >= 2;
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return tunnel ? -reach_ : best;
    double axis_best = kInf, axis_clear = -reach_;
    for (const Item& item : buckets_[static_cast<size_t>(j) * nx_ + i]) {
      switch (item.type) {
        case kWall:
          best = std::min(best, RectDistance(plan_.walls[item.index], p));
          break;
        case kBox:
          if (with_boxes) best = std::min(best, RectDistance(boxes_[item.index], p));
          break;
        case kColumn: {
          const Circle& c = plan_.columns[item.index];
          best = std::min(best, (p - c.center_W).norm() - c.radius_m);
          break;
        }
        case kSegment: {
          const size_t k = static_cast<size_t>(item.index);
          const Eigen::Vector2d a = plan_.tunnel_axis_W[k], b = plan_.tunnel_axis_W[k + 1];
          const double len = (b - a).norm();
          const Eigen::Vector2d dir = (b - a) / len;
          const double u = (p - a).dot(dir);
          double uc = std::clamp(u, 0.0, len);
          const bool first = k == 0, last = k + 2 == plan_.tunnel_axis_W.size();
          if (first && u < 0.0) uc = u;
          if (last && u > len) uc = u;
          const double d = (p - (a + uc * dir)).norm();
          if (d < axis_best) {
            axis_best = d;
            const double s = seg_s_[k] + uc;
            axis_clear = std::min({plan_.tunnel_half_width_m - d, s, length_ - s});
          }
          break;
        }
      }
    }
    if (tunnel) best = std::min(best, axis_clear);
    return best;
  }

 private:
  static constexpr double kBucket = 2.0;
  enum { kWall, kBox, kColumn, kSegment };
  struct Item {
    int type;
    int index;
  };
  const FloorPlan& plan_;
  std::vector<Rect> boxes_;
  double reach_;
  Eigen::Vector2d lo_;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<Item>> buckets_;
  std::vector<double> seg_s_;
  double length_ = 0.0;
};

// Visits points every `step` along the person's path (its legs, the closing leg of a loop).
template <typename Visit>
void WalkPath(const MovingBox& m, double step, const Visit& visit) {
  const size_t n = m.waypoints_W.size();
  visit(m.waypoints_W[0].head<2>().eval());
  const size_t legs = n < 2 ? 0 : (m.loop ? n : n - 1);
  for (size_t i = 0; i < legs; ++i) {
    const Eigen::Vector2d a = m.waypoints_W[i].head<2>();
    const Eigen::Vector2d b = m.waypoints_W[(i + 1) % n].head<2>();
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 1; k <= steps; ++k) visit((a + (b - a) * (static_cast<double>(k) / steps)).eval());
  }
}

// Horizontal distance from p to a person's square footprint centred at c.
inline double SquareDistance(const Eigen::Vector2d& c, double half, const Eigen::Vector2d& p) {
  return ((p - c).cwiseAbs() - Eigen::Vector2d::Constant(half)).cwiseMax(0.0).norm();
}

struct PathCheck {
  double clearance_m = kInf;  ///< Footprint circle to walls and boxes.
  double start_m = kInf;      ///< Footprint square to the start.
};

inline PathCheck CheckPath(const MovingBox& m, const ClearanceField& field,
                           const Eigen::Vector2d& start, double step) {
  PathCheck c;
  const double half = 0.5 * std::max(m.size_m.x(), m.size_m.y());
  const double radius = half * std::sqrt(2.0);
  WalkPath(m, step, [&](const Eigen::Vector2d& p) {
    c.clearance_m = std::min(c.clearance_m, field.At(p) - radius);
    c.start_m = std::min(c.start_m, SquareDistance(p, half, start));
  });
  return c;
}

// Smallest distance from box r to the walls, columns and tunnel walls of the plan (-1 on
// overlap). Tunnel walls are checked along the box outline every 2 cm.
inline double BoxWallDistance(const FloorPlan& plan, const Rect& r) {
  double best = kInf;
  for (const Rect& w : plan.walls) best = std::min(best, RectRectDistance(r, w));
  for (const Circle& c : plan.columns) {
    best = std::min(best, RectDistance(r, c.center_W) - c.radius_m);
  }
  if (plan.tunnel_axis_W.size() >= 2) {
    const ClearanceField field(plan, {}, 2.0);
    const auto corners = Corners(r);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d a = corners[k], b = corners[(k + 1) % 4];
      const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.02)));
      for (int i = 0; i <= steps; ++i) {
        best = std::min(best, field.At(a + (b - a) * (static_cast<double>(i) / steps), false));
      }
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Reachability: flood fills on a grid from the start, at the drone's radius and at half the
// narrowest passage, with and without the boxes.

struct Reachability {
  int unreachable_regions = 0;
  double cut_off_area_m2 = 0.0;
  std::string failure;
};

inline std::vector<char> Fill(const std::vector<float>& clearance, int nx, int ny, int start,
                              double radius) {
  std::vector<char> reached(clearance.size(), 0);
  if (start < 0 || clearance[static_cast<size_t>(start)] < radius) return reached;
  std::deque<int> queue{start};
  reached[static_cast<size_t>(start)] = 1;
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    const int ci = c % nx, cj = c / nx;
    const int next[4][2] = {{ci - 1, cj}, {ci + 1, cj}, {ci, cj - 1}, {ci, cj + 1}};
    for (const auto& n : next) {
      if (n[0] < 0 || n[1] < 0 || n[0] >= nx || n[1] >= ny) continue;
      const int k = n[1] * nx + n[0];
      if (reached[static_cast<size_t>(k)] || clearance[static_cast<size_t>(k)] < radius) continue;
      reached[static_cast<size_t>(k)] = 1;
      queue.push_back(k);
    }
  }
  return reached;
}

// The grid of the flood fills. The clearance without boxes and the fills without boxes are
// computed once per layout; Check() adds the boxes near them only.
class ReachGrid {
 public:
  ReachGrid(const FloorPlan& plan, const Eigen::Vector2d& start, const WorldGeneratorOptions& o)
      : plan_(plan),
        cell_(o.grid_cell_m),
        drone_r_(o.reach_clearance_m - 0.5 * o.grid_cell_m),
        passage_r_(0.5 * o.min_passage_m),
        min_passage_m_(o.min_passage_m) {
    cap_ = std::max(drone_r_, passage_r_) + 0.1;
    const ClearanceField field(plan, {}, cap_);
    nx_ = std::max(1, static_cast<int>(std::ceil((plan.max_W.x() - plan.min_W.x()) / cell_)));
    ny_ = std::max(1, static_cast<int>(std::ceil((plan.max_W.y() - plan.min_W.y()) / cell_)));
    without_.resize(static_cast<size_t>(nx_) * ny_);
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        without_[static_cast<size_t>(j) * nx_ + i] =
            static_cast<float>(field.At(Center(i, j), false));
      }
    }
    const int si = static_cast<int>((start.x() - plan.min_W.x()) / cell_);
    const int sj = static_cast<int>((start.y() - plan.min_W.y()) / cell_);
    start_ = (si >= 0 && sj >= 0 && si < nx_ && sj < ny_) ? sj * nx_ + si : -1;
    ref_drone_ = Fill(without_, nx_, ny_, start_, drone_r_);
    ref_pass_ = Fill(without_, nx_, ny_, start_, passage_r_);
  }

  Reachability Check(const std::vector<Rect>& boxes) const {
    Reachability result;
    std::vector<float> with = without_;
    for (const Rect& b : boxes) {
      const double e = b.half_m.norm() + cap_;
      const int i0 = std::max(0, static_cast<int>((b.center_W.x() - e - plan_.min_W.x()) / cell_));
      const int i1 =
          std::min(nx_ - 1, static_cast<int>((b.center_W.x() + e - plan_.min_W.x()) / cell_));
      const int j0 = std::max(0, static_cast<int>((b.center_W.y() - e - plan_.min_W.y()) / cell_));
      const int j1 =
          std::min(ny_ - 1, static_cast<int>((b.center_W.y() + e - plan_.min_W.y()) / cell_));
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          float& c = with[static_cast<size_t>(j) * nx_ + i];
          c = std::min(c, static_cast<float>(RectDistance(b, Center(i, j))));
        }
      }
    }
    const std::vector<char> box_drone = Fill(with, nx_, ny_, start_, drone_r_);
    const std::vector<char> box_pass = Fill(with, nx_, ny_, start_, passage_r_);
    const double cell_area = cell_ * cell_;
    for (const Region& region : plan_.regions) {
      int ref = 0, reached = 0, cut = 0, cut_pass = 0;
      const int i0 = std::max(0, static_cast<int>((region.min_W.x() - plan_.min_W.x()) / cell_));
      const int i1 =
          std::min(nx_ - 1, static_cast<int>((region.max_W.x() - plan_.min_W.x()) / cell_));
      const int j0 = std::max(0, static_cast<int>((region.min_W.y() - plan_.min_W.y()) / cell_));
      const int j1 =
          std::min(ny_ - 1, static_cast<int>((region.max_W.y() - plan_.min_W.y()) / cell_));
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          const size_t k = static_cast<size_t>(j) * nx_ + i;
          if (ref_drone_[k]) {
            ++ref;
            if (box_drone[k]) ++reached;
            if (!box_drone[k] && with[k] >= drone_r_) ++cut;
          }
          if (region.min_passage_m > 0.0 && ref_pass_[k] && !box_pass[k] && with[k] >= passage_r_) {
            ++cut_pass;
          }
        }
      }
      result.cut_off_area_m2 += cut * cell_area;
      if (ref == 0) {
        if (result.failure.empty()) {
          result.failure = region.name + " cannot be reached from the start even without boxes";
        }
        ++result.unreachable_regions;
      } else if (reached == 0) {
        ++result.unreachable_regions;
        if (result.failure.empty()) result.failure = "a box seals " + region.name + " off";
      } else if (cut * cell_area > kPocketArea && result.failure.empty()) {
        result.failure = "boxes cut " + Fmt(cut * cell_area, 2) + " m^2 of " + region.name +
                         " off from the start";
      } else if (cut_pass * cell_area > kPassagePocketArea && result.failure.empty()) {
        result.failure = "a box leaves a passage narrower than " + Fmt(min_passage_m_, 2) +
                         " m in " + region.name;
      }
    }
    return result;
  }

 private:
  Eigen::Vector2d Center(int i, int j) const {
    return plan_.min_W + cell_ * Eigen::Vector2d(i + 0.5, j + 0.5);
  }
  const FloorPlan& plan_;
  double cell_, drone_r_, passage_r_, min_passage_m_, cap_ = 1.0;
  int nx_ = 1, ny_ = 1, start_ = -1;
  std::vector<float> without_;
  std::vector<char> ref_drone_, ref_pass_;
};

inline Reachability CheckReachability(const FloorPlan& plan, const std::vector<Rect>& boxes,
                                      const Eigen::Vector2d& start,
                                      const WorldGeneratorOptions& o) {
  return ReachGrid(plan, start, o).Check(boxes);
}

// ---------------------------------------------------------------------------------------------
// Building blocks shared by the kinds

struct Draft {
  FloorPlan plan;
  TriangleMesh mesh;
  std::vector<std::string> comments;
  Eigen::Vector3d start_W = Eigen::Vector3d::Zero();
  double ceiling_m = 3.0;
  std::vector<OrientedBox> boxes;
  std::vector<MovingBox> people;
  std::vector<WorldParameter> parameters;
  std::string failure;
  /// Built on first use, once the layout and the start are final (and, for people, the boxes).
  std::unique_ptr<ReachGrid> reach;
  std::unique_ptr<ClearanceField> person_field;

  void Param(const std::string& name, const std::string& value) {
    parameters.push_back({name, value});
  }
};

inline MovingBox Person(Draw& draw) {
  MovingBox m;
  m.size_m = Eigen::Vector3d(kPersonSide, kPersonSide, draw.Real(1.7, 1.9));
  m.speed_mps = std::round(draw.Real(0.3, 1.5) * 100.0) / 100.0;
  return m;
}

inline Eigen::Vector3d Floor(const Eigen::Vector2d& p) {
  return Eigen::Vector3d(Draw::Mm(p.x()), Draw::Mm(p.y()), 0.0);
}

inline double Dwell(Draw& draw, double lo, double hi) {
  return std::round(draw.Real(lo, hi) * 10.0) / 10.0;
}

// Accepts a person whose path keeps clear of walls, boxes and the start.
inline bool PersonFits(const MovingBox& m, Draft& d, const WorldGeneratorOptions& o) {
  if (!d.person_field) {
    std::vector<Rect> boxes;
    for (const OrientedBox& b : d.boxes) boxes.push_back(RectOf(b));
    d.person_field = std::make_unique<ClearanceField>(d.plan, boxes, 1.0);
  }
  const PathCheck c = CheckPath(m, *d.person_field, d.start_W.head<2>(), o.path_step_m);
  return c.clearance_m >= kPersonMargin && c.start_m >= o.drone_radius_m + o.start_person_margin_m;
}

// Accepts a box clear of the walls, the other boxes and the start.
inline bool BoxFits(const Rect& r, Draft& d, const WorldGeneratorOptions& o) {
  if ((r.center_W.array() < d.plan.min_W.array()).any() ||
      (r.center_W.array() > d.plan.max_W.array()).any()) {
    return false;
  }
  if (BoxWallDistance(d.plan, r) < kBoxWallGap) return false;
  for (const OrientedBox& b : d.boxes) {
    if (RectRectDistance(r, RectOf(b)) < kBoxBoxGap) return false;
  }
  if (RectDistance(r, d.start_W.head<2>()) < o.drone_radius_m + o.start_wall_margin_m) return false;
  // Every region stays reachable with this box in place (cheaper here than a whole redraw).
  std::vector<Rect> boxes;
  for (const OrientedBox& b : d.boxes) boxes.push_back(RectOf(b));
  boxes.push_back(r);
  if (!d.reach) d.reach = std::make_unique<ReachGrid>(d.plan, d.start_W.head<2>(), o);
  return d.reach->Check(boxes).failure.empty();
}

inline std::string DescribePerson(const std::string& behaviour, const MovingBox& m) {
  double dwell = 0.0;
  for (double t : m.dwell_s) dwell = std::max(dwell, t);
  return behaviour + ", " + Fmt(m.speed_mps, 2) + " m/s, " + std::to_string(m.waypoints_W.size()) +
         " waypoints" + (m.loop ? ", loop" : "") +
         (dwell > 0.0 ? ", stands up to " + Fmt(dwell, 1) + " s" : "");
}
// Puts the box `r` (`height_m` high) in the draft if it fits, and its kind in `kinds` (written
// as the world's parameters by ParamBoxKinds once every box is placed).
inline bool AddBox(const Rect& r, double height_m, const std::string& what,
                   const WorldGeneratorOptions& o, Draft* d, std::vector<std::string>* kinds) {
  if (!BoxFits(r, *d, o)) return false;
  d->boxes.push_back(BoxOf(r, height_m));
  kinds->push_back(what);
  return true;
}

inline void ParamBoxKinds(const std::vector<std::string>& kinds, Draft* d) {
  for (size_t i = 0; i < kinds.size(); ++i) d->Param("box_" + std::to_string(i + 1), kinds[i]);
}

// Puts person n (0-based) of the draft on the floor points `wps`, standing `dwell` seconds at
// each (none at all when every dwell is 0), if the walk fits the draft; `what` describes the
// behaviour in the world's parameters. Returns whether the person was placed.
inline bool AddPerson(MovingBox m, const std::vector<Eigen::Vector2d>& wps,
                      const std::vector<double>& dwell, const std::string& what, int n,
                      const WorldGeneratorOptions& o, Draft* d) {
  for (const Eigen::Vector2d& q : wps) m.waypoints_W.push_back(Floor(q));
  m.dwell_s = dwell;
  if (!MovingBoxDwells(m)) m.dwell_s.clear();
  if (!PersonFits(m, *d, o)) return false;
  d->people.push_back(m);
  d->Param("person_" + std::to_string(n + 1), DescribePerson(what, m));
  return true;
}

// The kinds (world_generator_{office,tunnel,hall}.cc): each fills `d` from `draw`, or returns
// false when this attempt's draw does not make a valid world (the caller draws again).
bool DrawOffice(Draw& draw, const WorldGeneratorOptions& o, Draft* d);
bool DrawTunnel(Draw& draw, const WorldGeneratorOptions& o, Draft* d);
bool DrawHall(Draw& draw, const WorldGeneratorOptions& o, Draft* d);

}  // namespace worldgen_internal
}  // namespace vantage
