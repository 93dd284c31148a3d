#include "core/sim/world_generator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <random>

#include "core/common/angles.h"

namespace vantage {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Rect = FloorPlan::Rect;
using Circle = FloorPlan::Circle;
using Region = FloorPlan::Region;

// Person footprint: a square of 0.5 m, checked as the circle around it (conservative).
constexpr double kPersonSide = 0.5;
const double kPersonRadius = 0.5 * kPersonSide * std::sqrt(2.0);
// Clearances of the sanity checks beyond the shapes themselves [m].
constexpr double kPersonMargin = 0.03;
constexpr double kBoxWallGap = 0.01;
constexpr double kBoxBoxGap = 0.05;
// Free area a box may cut off from the start in a region (a pocket behind a box in a corner)
// and in a passage region at the passage width [m^2].
constexpr double kPocketArea = 1.0;
constexpr double kPassagePocketArea = 0.25;
// Tries per box or person within one draw before the draw fails.
constexpr int kItemTries = 40;
// Every room's door to the corridor is at least this wide [m]: the planner's default clearance
// (0.3 m radius + 0.2 m margin) on its 0.2 m grid needs about 1.1 m. Doors between rooms are
// drawn from 0.9 m.
constexpr double kMainDoorMin = 1.2;
// Largest hall floor [m^2], for the same reason (every column adds about ten viewpoints).
constexpr double kMaxHallArea = 450.0;
// Largest office floor [m^2]: keeps missions near 100-400 viewpoints with default options.
constexpr double kMaxOfficeArea = 380.0;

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

uint64_t SplitMix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

uint64_t SubSeed(WorldKind kind, uint64_t seed, int attempt) {
  return SplitMix(SplitMix(seed * 4 + static_cast<uint64_t>(kind)) +
                  static_cast<uint64_t>(attempt));
}

std::string Fmt(double v, int decimals = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v == 0.0 ? 0.0 : v);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// 2-D geometry

Eigen::Vector2d ToRect(const Rect& r, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - r.center_W;
  if (r.yaw_rad == 0.0) return d;  // walls: no trigonometry per query
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  return Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
}

double RectDistance(const Rect& r, const Eigen::Vector2d& p) {
  return (ToRect(r, p).cwiseAbs() - r.half_m).cwiseMax(0.0).norm();
}

std::array<Eigen::Vector2d, 4> Corners(const Rect& r) {
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  const Eigen::Vector2d u(c, s), v(-s, c);
  return {r.center_W - r.half_m.x() * u - r.half_m.y() * v,
          r.center_W + r.half_m.x() * u - r.half_m.y() * v,
          r.center_W + r.half_m.x() * u + r.half_m.y() * v,
          r.center_W - r.half_m.x() * u + r.half_m.y() * v};
}

// Separating axis test of two rectangles.
bool RectsOverlap(const Rect& a, const Rect& b) {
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
double RectRectDistance(const Rect& a, const Rect& b) {
  if (RectsOverlap(a, b)) return -1.0;
  double best = kInf;
  for (const Eigen::Vector2d& p : Corners(a)) best = std::min(best, RectDistance(b, p));
  for (const Eigen::Vector2d& p : Corners(b)) best = std::min(best, RectDistance(a, p));
  return best;
}

Rect AlignedRect(double x0, double y0, double x1, double y1) {
  Rect r;
  r.center_W = Eigen::Vector2d(0.5 * (x0 + x1), 0.5 * (y0 + y1));
  r.half_m = Eigen::Vector2d(0.5 * std::abs(x1 - x0), 0.5 * std::abs(y1 - y0));
  return r;
}

Rect RectOf(const OrientedBox& b) {
  Rect r;
  r.center_W = b.center_W.head<2>();
  r.half_m = 0.5 * b.size_m.head<2>();
  r.yaw_rad = b.yaw_rad;
  return r;
}

OrientedBox BoxOf(const Rect& r, double height_m) {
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
double SquareDistance(const Eigen::Vector2d& c, double half, const Eigen::Vector2d& p) {
  return ((p - c).cwiseAbs() - Eigen::Vector2d::Constant(half)).cwiseMax(0.0).norm();
}

struct PathCheck {
  double clearance_m = kInf;  ///< Footprint circle to walls and boxes.
  double start_m = kInf;      ///< Footprint square to the start.
};

PathCheck CheckPath(const MovingBox& m, const ClearanceField& field, const Eigen::Vector2d& start,
                    double step) {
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
double BoxWallDistance(const FloorPlan& plan, const Rect& r) {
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

std::vector<char> Fill(const std::vector<float>& clearance, int nx, int ny, int start,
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

Reachability CheckReachability(const FloorPlan& plan, const std::vector<Rect>& boxes,
                               const Eigen::Vector2d& start, const WorldGeneratorOptions& o) {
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

MovingBox Person(Draw& draw) {
  MovingBox m;
  m.size_m = Eigen::Vector3d(kPersonSide, kPersonSide, draw.Real(1.7, 1.9));
  m.speed_mps = std::round(draw.Real(0.3, 1.5) * 100.0) / 100.0;
  return m;
}

Eigen::Vector3d Floor(const Eigen::Vector2d& p) {
  return Eigen::Vector3d(Draw::Mm(p.x()), Draw::Mm(p.y()), 0.0);
}

double Dwell(Draw& draw, double lo, double hi) {
  return std::round(draw.Real(lo, hi) * 10.0) / 10.0;
}

// Accepts a person whose path keeps clear of walls, boxes and the start.
bool PersonFits(const MovingBox& m, Draft& d, const WorldGeneratorOptions& o) {
  if (!d.person_field) {
    std::vector<Rect> boxes;
    for (const OrientedBox& b : d.boxes) boxes.push_back(RectOf(b));
    d.person_field = std::make_unique<ClearanceField>(d.plan, boxes, 1.0);
  }
  const PathCheck c = CheckPath(m, *d.person_field, d.start_W.head<2>(), o.path_step_m);
  return c.clearance_m >= kPersonMargin && c.start_m >= o.drone_radius_m + o.start_person_margin_m;
}

// Accepts a box clear of the walls, the other boxes and the start.
bool BoxFits(const Rect& r, Draft& d, const WorldGeneratorOptions& o) {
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

std::string DescribePerson(const std::string& behaviour, const MovingBox& m) {
  double dwell = 0.0;
  for (double t : m.dwell_s) dwell = std::max(dwell, t);
  return behaviour + ", " + Fmt(m.speed_mps, 2) + " m/s, " + std::to_string(m.waypoints_W.size()) +
         " waypoints" + (m.loop ? ", loop" : "") +
         (dwell > 0.0 ? ", stands up to " + Fmt(dwell, 1) + " s" : "");
}

// ---------------------------------------------------------------------------------------------
// Office

struct Door {
  Eigen::Vector2d center_W = Eigen::Vector2d::Zero();
  double width_m = 1.0;
  bool in_x_wall = true;  ///< In a wall running along x (the door is crossed along y).
  int room = -1;          ///< Room index on one side.
  int other_room = -1;    ///< Room on the other side, or -1 for a corridor.
  int corridor = -1;      ///< Corridor on the other side, or -1.
  double wall_lo = 0.0, wall_hi = 0.0;  ///< The wall's extent across the door (y or x) [m].
};

struct Room {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
  std::vector<int> doors;
};

struct Corridor {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
  bool along_x = true;
};

struct Band {
  bool corridor = false;
  int door_side = 0;  ///< Rooms: +1 doors in the north wall, -1 in the south wall.
  double y0 = 0.0, y1 = 0.0;
};

// Wall along x from x0 to x1 at y0..y1 with door gaps [a, b] (sorted, inside).
void WallAlongX(FloorPlan* plan, double x0, double x1, double y0, double y1,
                std::vector<std::pair<double, double>> gaps) {
  std::sort(gaps.begin(), gaps.end());
  double x = x0;
  for (const auto& g : gaps) {
    if (g.first - x > 1e-6) plan->walls.push_back(AlignedRect(x, y0, g.first, y1));
    x = g.second;
  }
  if (x1 - x > 1e-6) plan->walls.push_back(AlignedRect(x, y0, x1, y1));
}

void WallAlongY(FloorPlan* plan, double x0, double x1, double y0, double y1,
                std::vector<std::pair<double, double>> gaps) {
  std::sort(gaps.begin(), gaps.end());
  double y = y0;
  for (const auto& g : gaps) {
    if (g.first - y > 1e-6) plan->walls.push_back(AlignedRect(x0, y, x1, g.first));
    y = g.second;
  }
  if (y1 - y > 1e-6) plan->walls.push_back(AlignedRect(x0, y, x1, y1));
}

// Interior widths of rooms filling `total` metres with partitions of thickness t, each >= 2.5 m.
std::vector<double> RoomWidths(Draw& draw, double total, double t) {
  const double mean = draw.Real(3.0, 6.0);
  int n = std::max(1, static_cast<int>(std::round(total / mean)));
  std::vector<double> w;
  for (;; --n) {
    std::vector<double> weights(static_cast<size_t>(n));
    double sum = 0.0;
    for (double& x : weights) sum += (x = draw.Real(0.75, 1.25));
    const double inner = total - (n - 1) * t;
    w.clear();
    double used = 0.0;
    for (int i = 0; i < n; ++i) {
      const double width = i + 1 == n ? inner - used : Draw::Mm(inner * weights[i] / sum);
      w.push_back(width);
      used += width;
    }
    if (*std::min_element(w.begin(), w.end()) >= 2.5 || n == 1) return w;
  }
}

bool DrawOffice(Draw& draw, const WorldGeneratorOptions& o, Draft* d) {
  const double length = o.size_m ? Draw::Mm(*o.size_m) : draw.Real(15.0, 40.0);
  const double t = draw.Real(0.10, 0.20);
  const double h = draw.Real(2.5, 3.5);
  // Layout from south to north.
  // Layouts whose narrowest version fits the floor area: one side, both sides, two corridors.
  const double budget_y = kMaxOfficeArea / length;
  const double two_ok = budget_y >= 4 * 3.0 + 2 * 1.6 + 7 * t ? 0.6 : 0.0;
  const double both_ok = budget_y >= 2 * 3.0 + 1.6 + 4 * t ? 0.45 : 0.0;
  const int layout = draw.Pick({0.25, both_ok, two_ok});
  std::vector<Band> bands;
  auto rooms_band = [&](int door_side) {
    Band b;
    b.door_side = door_side;
    return b;
  };
  Band corridor_band;
  corridor_band.corridor = true;
  if (layout == 0) {
    if (draw.Chance(0.5)) {
      bands.push_back(corridor_band);
      bands.push_back(rooms_band(-1));
    } else {
      bands.push_back(rooms_band(+1));
      bands.push_back(corridor_band);
    }
  } else {
    for (int k = 0; k < (layout == 1 ? 1 : 2); ++k) {
      bands.push_back(rooms_band(+1));
      bands.push_back(corridor_band);
      bands.push_back(rooms_band(-1));
    }
  }
  // Band depths; when the floor would exceed kMaxOfficeArea the part above the minimum depths
  // shrinks in proportion (so long offices get fewer, shallower bands of rooms).
  std::vector<double> depths, minimum;
  for (const Band& b : bands) {
    depths.push_back(b.corridor ? draw.Real(1.6, 3.0) : draw.Real(3.0, 6.0));
    minimum.push_back(b.corridor ? 1.6 : 3.0);
  }
  const double walls_y = (bands.size() + 1) * t;
  double total = walls_y, total_min = walls_y;
  for (size_t b = 0; b < bands.size(); ++b) {
    total += depths[b];
    total_min += minimum[b];
  }
  const double max_width = kMaxOfficeArea / length;
  if (total > max_width && total > total_min) {
    const double f = std::max(0.0, (max_width - total_min) / (total - total_min));
    for (size_t b = 0; b < bands.size(); ++b) {
      depths[b] = Draw::Mm(minimum[b] + f * (depths[b] - minimum[b]));
    }
  }
  double y = t;
  std::vector<double> corridor_widths;
  for (size_t b = 0; b < bands.size(); ++b) {
    if (bands[b].corridor) corridor_widths.push_back(depths[b]);
    bands[b].y0 = y;
    bands[b].y1 = Draw::Mm(y + depths[b]);
    y = bands[b].y1 + t;
  }
  const double width = Draw::Mm(y);
  FloorPlan& plan = d->plan;
  plan.min_W = Eigen::Vector2d(0.0, 0.0);
  plan.max_W = Eigen::Vector2d(length, width);
  // Perimeter.
  plan.walls.push_back(AlignedRect(0.0, 0.0, length, t));
  plan.walls.push_back(AlignedRect(0.0, width - t, length, width));
  plan.walls.push_back(AlignedRect(0.0, t, t, width - t));
  plan.walls.push_back(AlignedRect(length - t, t, length, width - t));

  // The connector between two corridors runs through bands 2 and 3 at x = xc .. xc + wc.
  double xc = 0.0, wc = 0.0;
  if (layout == 2) {
    wc = draw.Real(1.6, 3.0);
    xc = draw.Real(2.0 * t + 3.0, length - 2.0 * t - 3.0 - wc);
    corridor_widths.push_back(wc);
  }
  std::vector<Corridor> corridors;
  std::vector<int> band_corridor(bands.size(), -1);
  for (size_t b = 0; b < bands.size(); ++b) {
    if (!bands[b].corridor) continue;
    band_corridor[b] = static_cast<int>(corridors.size());
    corridors.push_back(
        {Eigen::Vector2d(t, bands[b].y0), Eigen::Vector2d(length - t, bands[b].y1), true});
  }
  if (layout == 2) {
    corridors.push_back(
        {Eigen::Vector2d(xc, bands[2].y0), Eigen::Vector2d(xc + wc, bands[3].y1), false});
  }
  // Rooms and their main doors. gaps[k] collects the door gaps in the wall north of band k.
  std::vector<Room> rooms;
  std::vector<Door> doors;
  std::vector<std::vector<std::pair<double, double>>> gaps(bands.size());
  std::vector<double> main_door_widths;
  for (size_t b = 0; b < bands.size(); ++b) {
    const Band& band = bands[b];
    if (band.corridor) continue;
    std::vector<std::pair<double, double>> spans;  // room-filled x intervals of the band
    if (layout == 2 && (b == 2 || b == 3)) {
      spans = {{t, xc - t}, {xc + wc + t, length - t}};
    } else {
      spans = {{t, length - t}};
    }
    for (const auto& span : spans) {
      const std::vector<double> widths = RoomWidths(draw, span.second - span.first, t);
      double x = span.first;
      for (size_t r = 0; r < widths.size(); ++r) {
        Room room;
        room.lo = Eigen::Vector2d(x, band.y0);
        room.hi = Eigen::Vector2d(Draw::Mm(x + widths[r]), band.y1);
        x = room.hi.x();
        if (r + 1 < widths.size()) {
          x = Draw::Mm(x + t);
        }
        rooms.push_back(room);
      }
    }
  }
  // Room indices per band in x order.
  std::vector<std::vector<int>> band_rooms(bands.size());
  {
    size_t next = 0;
    for (size_t b = 0; b < bands.size(); ++b) {
      if (bands[b].corridor) continue;
      while (next < rooms.size() && std::abs(rooms[next].lo.y() - bands[b].y0) < 1e-9) {
        band_rooms[b].push_back(static_cast<int>(next++));
      }
    }
  }
  // Partition walls and the connector walls.
  std::vector<std::vector<std::pair<double, double>>> partition_gaps(rooms.size());
  for (size_t b = 0; b < bands.size(); ++b) {
    if (bands[b].corridor) continue;
    const int corridor = band_corridor[b + bands[b].door_side];
    const double wall_y0 = bands[b].door_side > 0 ? bands[b].y1 : bands[b].y0 - t;
    for (int r : band_rooms[b]) {
      Room& room = rooms[static_cast<size_t>(r)];
      const double room_w = room.hi.x() - room.lo.x();
      const double w = std::min(draw.Real(kMainDoorMin, 1.6), room_w - 0.6);
      const double cx = draw.Real(room.lo.x() + 0.3 + 0.5 * w, room.hi.x() - 0.3 - 0.5 * w);
      Door door;
      door.center_W = Eigen::Vector2d(cx, wall_y0 + 0.5 * t);
      door.width_m = Draw::Mm(w);
      door.in_x_wall = true;
      door.room = r;
      door.corridor = corridor;
      door.wall_lo = wall_y0;
      door.wall_hi = wall_y0 + t;
      room.doors.push_back(static_cast<int>(doors.size()));
      doors.push_back(door);
      main_door_widths.push_back(door.width_m);
      const size_t wall_band = bands[b].door_side > 0 ? b : b - 1;
      gaps[wall_band].push_back({cx - 0.5 * door.width_m, cx + 0.5 * door.width_m});
    }
    // Second doors through the partition to the east neighbour.
    for (size_t k = 0; k + 1 < band_rooms[b].size(); ++k) {
      Room& a = rooms[static_cast<size_t>(band_rooms[b][k])];
      Room& c = rooms[static_cast<size_t>(band_rooms[b][k + 1])];
      if (c.lo.x() - a.hi.x() > t + 1e-6) continue;  // the connector lies between them
      if (!draw.Chance(0.3)) continue;
      const double depth = a.hi.y() - a.lo.y();
      const double w = std::min(draw.Real(0.9, 1.6), depth - 0.6);
      const double cy = draw.Real(a.lo.y() + 0.3 + 0.5 * w, a.hi.y() - 0.3 - 0.5 * w);
      Door door;
      door.center_W = Eigen::Vector2d(a.hi.x() + 0.5 * t, cy);
      door.width_m = Draw::Mm(w);
      door.in_x_wall = false;
      door.room = band_rooms[b][k];
      door.other_room = band_rooms[b][k + 1];
      door.wall_lo = a.hi.x();
      door.wall_hi = c.lo.x();
      a.doors.push_back(static_cast<int>(doors.size()));
      c.doors.push_back(static_cast<int>(doors.size()));
      partition_gaps[static_cast<size_t>(band_rooms[b][k])].push_back(
          {cy - 0.5 * door.width_m, cy + 0.5 * door.width_m});
      doors.push_back(door);
    }
    for (size_t k = 0; k + 1 < band_rooms[b].size(); ++k) {
      const Room& a = rooms[static_cast<size_t>(band_rooms[b][k])];
      const Room& c = rooms[static_cast<size_t>(band_rooms[b][k + 1])];
      if (c.lo.x() - a.hi.x() > t + 1e-6) continue;
      WallAlongY(&plan, a.hi.x(), c.lo.x(), a.lo.y(), a.hi.y(),
                 partition_gaps[static_cast<size_t>(band_rooms[b][k])]);
    }
  }
  if (layout == 2) {
    // Connector side walls from the wall north of corridor 1 to the wall south of corridor 2.
    const double y0 = bands[2].y0, y1 = bands[3].y1;
    plan.walls.push_back(AlignedRect(xc - t, y0, xc, y1));
    plan.walls.push_back(AlignedRect(xc + wc, y0, xc + wc + t, y1));
    gaps[1].push_back({xc, xc + wc});
    gaps[2].push_back({xc - t, xc + wc + t});  // the connector walls run through this line
    gaps[3].push_back({xc, xc + wc});
  }
  // Walls between bands.
  for (size_t b = 0; b + 1 < bands.size(); ++b) {
    WallAlongX(&plan, t, length - t, bands[b].y1, bands[b].y1 + t, gaps[b]);
  }
  // Regions.
  for (size_t c = 0; c < corridors.size(); ++c) {
    plan.regions.push_back(
        {(corridors[c].along_x ? "corridor " : "connecting corridor ") + std::to_string(c + 1),
         corridors[c].lo, corridors[c].hi, o.min_passage_m});
  }
  for (size_t r = 0; r < rooms.size(); ++r) {
    plan.regions.push_back({"room " + std::to_string(r + 1), rooms[r].lo, rooms[r].hi, 0.0});
  }
  // Start: at one end of the first corridor, on its centre line.
  const Corridor& c0 = corridors[0];
  const bool west = draw.Chance(0.5);
  const double sx = west ? c0.lo.x() + draw.Real(0.9, 1.5) : c0.hi.x() - draw.Real(0.9, 1.5);
  d->start_W = Eigen::Vector3d(Draw::Mm(sx), Draw::Mm(0.5 * (c0.lo.y() + c0.hi.y())), 1.0);
  d->ceiling_m = h;

  // Mesh: every wall a closed box.
  for (const Rect& w : plan.walls) {
    d->mesh.AddAlignedBox(
        Eigen::Vector3d(w.center_W.x() - w.half_m.x(), w.center_W.y() - w.half_m.y(), 0.0),
        Eigen::Vector3d(w.center_W.x() + w.half_m.x(), w.center_W.y() + w.half_m.y(), h));
  }
  int extra_doors = 0;
  double door_min = kInf, door_max = 0.0;
  for (const Door& door : doors) {
    door_min = std::min(door_min, door.width_m);
    door_max = std::max(door_max, door.width_m);
    if (door.other_room >= 0) ++extra_doors;
  }
  const char* layout_names[] = {"rooms on one side of a corridor",
                                "rooms on both sides of a corridor",
                                "two corridors with rooms on both sides and a connecting corridor"};
  d->Param("size_x_m", Fmt(length));
  d->Param("size_y_m", Fmt(width));
  d->Param("wall_height_m", Fmt(h));
  d->Param("wall_thickness_m", Fmt(t));
  d->Param("layout", layout_names[layout]);
  std::string widths;
  for (double w : corridor_widths) widths += (widths.empty() ? "" : ", ") + Fmt(w);
  d->Param("corridor_widths_m", widths);
  d->Param("rooms", std::to_string(rooms.size()));
  d->Param("doors",
           std::to_string(doors.size()) + " (" + std::to_string(extra_doors) + " between rooms)");
  d->Param("door_widths_m", Fmt(door_min) + " .. " + Fmt(door_max));
  d->comments.push_back("vantage generated office: " + Fmt(length, 2) + " x " + Fmt(width, 2) +
                        " m, walls " + Fmt(t, 3) + " m thick and " + Fmt(h, 2) + " m high");
  d->comments.push_back(std::string(layout_names[layout]) + "; " + std::to_string(rooms.size()) +
                        " rooms, " + std::to_string(doors.size()) + " doors " + Fmt(door_min, 2) +
                        ".." + Fmt(door_max, 2) + " m; corridors " + widths + " m");
  d->comments.push_back("every wall a closed box with outward normals; no floor or ceiling");

  // Boxes.
  const int box_count = o.boxes ? *o.boxes : draw.Int(0, 8);
  std::vector<std::string> box_kinds;
  for (int n = 0; n < box_count; ++n) {
    bool placed = false;
    for (int attempt = 0; attempt < kItemTries && !placed; ++attempt) {
      const int kind = draw.Pick({0.45, 0.3, 0.25});
      const double height = draw.Real(0.4, 2.0);
      Rect r;
      std::string what;
      if (kind == 0) {
        // By a wall of a room or a corridor (a passage of min_passage_m stays in a corridor).
        const bool in_room = draw.Chance(0.7);
        Eigen::Vector2d lo, hi;
        double max_depth = 1.0;
        if (in_room) {
          const Room& room =
              rooms[static_cast<size_t>(draw.Int(0, static_cast<int>(rooms.size()) - 1))];
          lo = room.lo;
          hi = room.hi;
        } else {
          const Corridor& c =
              corridors[static_cast<size_t>(draw.Int(0, static_cast<int>(corridors.size()) - 1))];
          lo = c.lo;
          hi = c.hi;
          const double across = c.along_x ? hi.y() - lo.y() : hi.x() - lo.x();
          max_depth = std::min(1.0, across - o.min_passage_m - 0.25);
        }
        if (max_depth < 0.3) continue;
        const double along = draw.Real(0.3, 1.5), depth = draw.Real(0.3, max_depth);
        const double gap = draw.Real(0.02, 0.2);
        const int side = draw.Int(0, 3);  // south, north, west, east
        const bool x_wall = side < 2;
        const double span_lo = x_wall ? lo.x() : lo.y(), span_hi = x_wall ? hi.x() : hi.y();
        if (span_hi - span_lo < along + 0.1) continue;
        const double c_along = draw.Real(span_lo + 0.5 * along, span_hi - 0.5 * along);
        double c_across;
        if (side == 0)
          c_across = lo.y() + gap + 0.5 * depth;
        else if (side == 1)
          c_across = hi.y() - gap - 0.5 * depth;
        else if (side == 2)
          c_across = lo.x() + gap + 0.5 * depth;
        else
          c_across = hi.x() - gap - 0.5 * depth;
        r.center_W =
            x_wall ? Eigen::Vector2d(c_along, c_across) : Eigen::Vector2d(c_across, c_along);
        r.half_m = 0.5 * (x_wall ? Eigen::Vector2d(along, depth) : Eigen::Vector2d(depth, along));
        what = in_room ? "by a room wall" : "by a corridor wall";
      } else if (kind == 1) {
        // Standing in a corridor, leaving min_passage_m on one side.
        const Corridor& c =
            corridors[static_cast<size_t>(draw.Int(0, static_cast<int>(corridors.size()) - 1))];
        const double across_span = c.along_x ? c.hi.y() - c.lo.y() : c.hi.x() - c.lo.x();
        const double max_across = std::min(1.0, across_span - o.min_passage_m - 0.35);
        if (max_across < 0.3) continue;
        const double across = draw.Real(0.3, max_across), along = draw.Real(0.4, 1.5);
        const double free_side = across_span - across - o.min_passage_m - 0.05;  // for the offset
        const double offset = draw.Real(0.1, std::max(0.1, free_side));
        const bool near_low = draw.Chance(0.5);
        const double a_lo = c.along_x ? c.lo.x() : c.lo.y(), a_hi = c.along_x ? c.hi.x() : c.hi.y();
        const double c_along = draw.Real(a_lo + 0.5 * along + 0.5, a_hi - 0.5 * along - 0.5);
        const double lo_across = c.along_x ? c.lo.y() : c.lo.x();
        const double hi_across = c.along_x ? c.hi.y() : c.hi.x();
        const double c_across =
            near_low ? lo_across + offset + 0.5 * across : hi_across - offset - 0.5 * across;
        r.center_W =
            c.along_x ? Eigen::Vector2d(c_along, c_across) : Eigen::Vector2d(c_across, c_along);
        r.half_m =
            0.5 * (c.along_x ? Eigen::Vector2d(along, across) : Eigen::Vector2d(across, along));
        if (draw.Chance(0.4)) r.yaw_rad = draw.Real(-0.3, 0.3);
        what = "in a corridor";
      } else {
        // In a doorway: blocks a door of a room that has another door, else leaves >= 1.0 m.
        if (doors.empty()) continue;
        const Door& door =
            doors[static_cast<size_t>(draw.Int(0, static_cast<int>(doors.size()) - 1))];
        const bool other_way =
            rooms[static_cast<size_t>(door.room)].doors.size() >= 2 &&
            (door.other_room < 0 || rooms[static_cast<size_t>(door.other_room)].doors.size() >= 2);
        const double wall_t = door.wall_hi - door.wall_lo;
        double along, depth, c_along, c_across;
        const double door_c_along = door.in_x_wall ? door.center_W.x() : door.center_W.y();
        const double wall_mid = 0.5 * (door.wall_lo + door.wall_hi);
        if (other_way) {
          // Wider than the door, just inside the room, 3 cm off the wall face.
          along = Draw::Mm(door.width_m + draw.Real(0.2, 0.6));
          depth = draw.Real(0.3, 0.7);
          c_along = door_c_along + draw.Real(-0.05, 0.05);
          const Room& room = rooms[static_cast<size_t>(door.room)];
          const double room_mid = door.in_x_wall ? 0.5 * (room.lo.y() + room.hi.y())
                                                 : 0.5 * (room.lo.x() + room.hi.x());
          const double sign = room_mid > wall_mid ? 1.0 : -1.0;
          c_across = wall_mid + sign * (0.5 * wall_t + 0.03 + 0.5 * depth);
          what = "blocking a door (the room has another)";
        } else {
          const double max_along = door.width_m - 2.0 * o.reach_clearance_m - 0.05;
          if (max_along < 0.3) continue;
          along = draw.Real(0.3, max_along);
          depth = draw.Real(std::max(0.3, wall_t), 0.6);
          const double sign = draw.Chance(0.5) ? 1.0 : -1.0;
          c_along = door_c_along + sign * (0.5 * door.width_m - 0.02 - 0.5 * along);
          c_across = wall_mid;
          what = "in a doorway, leaving " + Fmt(door.width_m - along - 0.02, 2) + " m";
        }
        r.center_W = door.in_x_wall ? Eigen::Vector2d(c_along, c_across)
                                    : Eigen::Vector2d(c_across, c_along);
        r.half_m =
            0.5 * (door.in_x_wall ? Eigen::Vector2d(along, depth) : Eigen::Vector2d(depth, along));
      }
      r.center_W = r.center_W.unaryExpr([](double v) { return Draw::Mm(v); });
      r.half_m = r.half_m.unaryExpr([](double v) { return Draw::Mm(v); });
      if (!BoxFits(r, *d, o)) continue;
      d->boxes.push_back(BoxOf(r, height));
      box_kinds.push_back(what);
      placed = true;
    }
    if (!placed) {
      d->failure = "no place found for box " + std::to_string(n + 1);
      return false;
    }
  }
  for (size_t i = 0; i < box_kinds.size(); ++i)
    d->Param("box_" + std::to_string(i + 1), box_kinds[i]);

  // People.
  const int person_count = o.people ? *o.people : draw.Int(0, 10);
  auto corridor_point = [&](const Corridor& c, double margin) {
    return Eigen::Vector2d(draw.Real(c.lo.x() + margin, c.hi.x() - margin),
                           draw.Real(c.lo.y() + margin, c.hi.y() - margin));
  };
  auto room_point = [&](const Room& room, double margin) {
    return Eigen::Vector2d(draw.Real(room.lo.x() + margin, room.hi.x() - margin),
                           draw.Real(room.lo.y() + margin, room.hi.y() - margin));
  };
  // The points in front of a door on both sides (0.8 m out, or the corridor's centre line).
  auto door_sides = [&](const Door& door, Eigen::Vector2d* room_side, Eigen::Vector2d* other_side) {
    const Room& room = rooms[static_cast<size_t>(door.room)];
    const Eigen::Vector2d n = door.in_x_wall ? Eigen::Vector2d(0, 1) : Eigen::Vector2d(1, 0);
    const Eigen::Vector2d room_mid = 0.5 * (room.lo + room.hi);
    const double sign = (room_mid - door.center_W).dot(n) > 0 ? 1.0 : -1.0;
    const double half_wall = 0.5 * (door.wall_hi - door.wall_lo);
    *room_side = door.center_W + sign * (half_wall + 0.8) * n;
    double out = half_wall + 0.8;
    if (door.corridor >= 0) {
      const Corridor& c = corridors[static_cast<size_t>(door.corridor)];
      out = std::abs((0.5 * (c.lo + c.hi) - door.center_W).dot(n)) + draw.Real(-0.2, 0.2);
    }
    *other_side = door.center_W - sign * out * n;
  };
  for (int n = 0; n < person_count; ++n) {
    bool placed = false;
    for (int attempt = 0; attempt < kItemTries && !placed; ++attempt) {
      MovingBox m = Person(draw);
      const int kind = draw.Pick({0.3, 0.25, 0.15, 0.15, 0.15});
      std::string what;
      std::vector<Eigen::Vector2d> wps;
      std::vector<double> dwell;
      if (kind == 0) {
        // Along a corridor, perhaps changing sides, standing a while at the ends.
        const Corridor& c =
            corridors[static_cast<size_t>(draw.Int(0, static_cast<int>(corridors.size()) - 1))];
        const Eigen::Vector2d a = corridor_point(c, 0.45), b = corridor_point(c, 0.45);
        if ((a - b).norm() < 3.0) continue;
        wps = {a, b};
        dwell = {draw.Chance(0.4) ? Dwell(draw, 2.0, 15.0) : 0.0,
                 draw.Chance(0.4) ? Dwell(draw, 2.0, 15.0) : 0.0};
        what = "walks along a corridor";
      } else if (kind == 1) {
        // From the corridor through a door into the room and back; may stop in the doorway.
        const Door& door =
            doors[static_cast<size_t>(draw.Int(0, static_cast<int>(doors.size()) - 1))];
        if (door.corridor < 0) continue;
        const Corridor& c = corridors[static_cast<size_t>(door.corridor)];
        Eigen::Vector2d inside, outside;
        door_sides(door, &inside, &outside);
        const Eigen::Vector2d far = corridor_point(c, 0.45);
        const Room& room = rooms[static_cast<size_t>(door.room)];
        wps = {far, outside, door.center_W, inside, room_point(room, 0.6)};
        const bool stops = draw.Chance(0.5);
        dwell = {draw.Chance(0.3) ? Dwell(draw, 2.0, 10.0) : 0.0, 0.0,
                 stops ? Dwell(draw, 3.0, 20.0) : 0.0, 0.0,
                 draw.Chance(0.6) ? Dwell(draw, 5.0, 40.0) : 0.0};
        what = stops ? "walks through a door into a room and stops in the doorway"
                     : "walks through a door into a room";
      } else if (kind == 2) {
        // Across a room.
        const Room& room =
            rooms[static_cast<size_t>(draw.Int(0, static_cast<int>(rooms.size()) - 1))];
        const Eigen::Vector2d a = room_point(room, 0.5), b = room_point(room, 0.5);
        if ((a - b).norm() < 1.5) continue;
        wps = {a, b};
        dwell = {draw.Chance(0.5) ? Dwell(draw, 2.0, 30.0) : 0.0,
                 draw.Chance(0.5) ? Dwell(draw, 2.0, 30.0) : 0.0};
        what = "walks across a room";
      } else if (kind == 3) {
        // A loop: through two neighbouring rooms and the corridor, or around a room.
        std::vector<int> pairs;
        for (size_t k = 0; k < doors.size(); ++k) {
          if (doors[k].other_room >= 0) pairs.push_back(static_cast<int>(k));
        }
        m.loop = true;
        if (!pairs.empty() && draw.Chance(0.6)) {
          const Door& mid = doors[static_cast<size_t>(
              pairs[static_cast<size_t>(draw.Int(0, static_cast<int>(pairs.size()) - 1))])];
          const Door& da =
              doors[static_cast<size_t>(rooms[static_cast<size_t>(mid.room)].doors[0])];
          const Door& db =
              doors[static_cast<size_t>(rooms[static_cast<size_t>(mid.other_room)].doors[0])];
          if (da.corridor < 0 || db.corridor < 0) continue;
          Eigen::Vector2d a_in, a_out, b_in, b_out, m_a, m_b;
          door_sides(da, &a_in, &a_out);
          door_sides(db, &b_in, &b_out);
          door_sides(mid, &m_a, &m_b);
          b_out.y() = a_out.y();  // one corridor lane
          wps = {a_out, da.center_W, a_in, m_a, mid.center_W, m_b, b_in, db.center_W, b_out};
          dwell.assign(wps.size(), 0.0);
          if (draw.Chance(0.4)) dwell[4] = Dwell(draw, 2.0, 10.0);
          what = "walks a loop through two rooms and the corridor";
        } else {
          const Room& room =
              rooms[static_cast<size_t>(draw.Int(0, static_cast<int>(rooms.size()) - 1))];
          const double inset = draw.Real(0.6, 1.2);
          const Eigen::Vector2d lo = room.lo + Eigen::Vector2d::Constant(inset);
          const Eigen::Vector2d hi = room.hi - Eigen::Vector2d::Constant(inset);
          if ((hi - lo).minCoeff() < 1.0) continue;
          wps = {lo, Eigen::Vector2d(hi.x(), lo.y()), hi, Eigen::Vector2d(lo.x(), hi.y())};
          dwell.assign(wps.size(), 0.0);
          what = "walks a loop around a room";
        }
      } else {
        // Stands still for a long while, steps a few metres, stands again.
        const bool in_corridor = draw.Chance(0.5);
        Eigen::Vector2d a, b;
        if (in_corridor) {
          const Corridor& c =
              corridors[static_cast<size_t>(draw.Int(0, static_cast<int>(corridors.size()) - 1))];
          a = corridor_point(c, 0.45);
          b = corridor_point(c, 0.45);
        } else {
          const Room& room =
              rooms[static_cast<size_t>(draw.Int(0, static_cast<int>(rooms.size()) - 1))];
          a = room_point(room, 0.5);
          b = room_point(room, 0.5);
        }
        if ((a - b).norm() < 1.0 || (a - b).norm() > 6.0) continue;
        wps = {a, b};
        dwell = {Dwell(draw, 20.0, 120.0), Dwell(draw, 20.0, 120.0)};
        what = in_corridor ? "stands in a corridor for a long while, then moves on"
                           : "stands in a room for a long while, then moves on";
      }
      for (const Eigen::Vector2d& p : wps) m.waypoints_W.push_back(Floor(p));
      m.dwell_s = dwell;
      if (!MovingBoxDwells(m)) m.dwell_s.clear();
      if (!PersonFits(m, *d, o)) continue;
      d->people.push_back(m);
      d->Param("person_" + std::to_string(n + 1), DescribePerson(what, m));
      placed = true;
    }
    if (!placed) {
      d->failure = "no path found for person " + std::to_string(n + 1);
      return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Tunnel

// The axis point and unit tangent at arc length s of a dense polyline.
AxisSample AxisAt(const std::vector<AxisSample>& axis, const std::vector<double>& s_of, double s) {
  size_t k = 1;
  while (k + 1 < axis.size() && s_of[k] < s) ++k;
  const double len = s_of[k] - s_of[k - 1];
  const double f = len > 0.0 ? std::clamp((s - s_of[k - 1]) / len, 0.0, 1.0) : 0.0;
  AxisSample out;
  out.p = axis[k - 1].p + f * (axis[k].p - axis[k - 1].p);
  out.t = ((1.0 - f) * axis[k - 1].t + f * axis[k].t).normalized();
  return out;
}

bool DrawTunnel(Draw& draw, const WorldGeneratorOptions& o, Draft* d) {
  const double width = draw.Real(3.0, 10.0);
  const double wall_h = draw.Real(2.0, 3.0);
  const bool flat = draw.Chance(0.2);
  const double rise = flat ? 0.0 : Draw::Mm(draw.Real(0.4, 1.0) * 0.5 * width);
  const double length = o.size_m ? Draw::Mm(*o.size_m) : draw.Real(20.0, width > 7.0 ? 35.0 : 50.0);
  const bool straight = draw.Chance(0.3);
  // Axis: straight pieces and circular bends, from (0, 0) heading +x.
  struct Piece {
    double length;
    double turn_rad;  // 0 for a straight piece
  };
  std::vector<Piece> pieces;
  std::string shape;
  if (straight) {
    pieces.push_back({length, 0.0});
    shape = "straight";
  } else {
    const int bends = draw.Int(1, 3);
    double left = length;
    int made = 0;
    for (int b = 0; b < bends && left > 4.0; ++b) {
      const double in = std::min(left - 2.0, draw.Real(2.0, std::max(2.5, 0.35 * length)));
      pieces.push_back({in, 0.0});
      left -= in;
      const double radius = draw.Real(std::max(width, 5.0), 2.5 * std::max(width, 5.0));
      double turn = draw.Real(30.0, 120.0) * kPi / 180.0;
      turn = std::min(turn, std::max(0.0, left - 2.0) / radius);
      if (turn < 10.0 * kPi / 180.0) break;
      if (draw.Chance(0.5)) turn = -turn;
      pieces.push_back({radius * std::abs(turn), turn});
      left -= radius * std::abs(turn);
      shape += std::string(made++ == 0 ? "" : ", ") + (turn > 0 ? "left " : "right ") +
               Fmt(std::abs(turn) * 180.0 / kPi, 0) + " deg bend of radius " + Fmt(radius, 1) +
               " m";
    }
    if (made == 0) shape = "straight";
    if (left > 1e-6) pieces.push_back({left, 0.0});
  }
  std::vector<AxisSample> axis;
  std::vector<double> s_of;
  Eigen::Vector2d p(0.0, 0.0);
  double heading = 0.0, s = 0.0;
  axis.push_back({p, Eigen::Vector2d(1.0, 0.0)});
  s_of.push_back(0.0);
  for (const Piece& piece : pieces) {
    if (piece.turn_rad == 0.0) {
      const int n = std::max(1, static_cast<int>(std::ceil(piece.length / 1.0)));
      const Eigen::Vector2d dir(std::cos(heading), std::sin(heading));
      const Eigen::Vector2d p0 = p;
      for (int i = 1; i <= n; ++i) {
        p = p0 + dir * (piece.length * i / n);
        axis.push_back({p, dir});
        s_of.push_back(s + piece.length * i / n);
      }
    } else {
      const double radius = piece.length / std::abs(piece.turn_rad);
      const double sign = piece.turn_rad > 0 ? 1.0 : -1.0;
      const Eigen::Vector2d centre =
          p + sign * radius * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
      const int n =
          std::max(2, static_cast<int>(std::ceil(std::max(
                          std::abs(piece.turn_rad) / (3.75 * kPi / 180.0), piece.length / 0.5))));
      const double h0 = heading;
      for (int i = 1; i <= n; ++i) {
        const double h = h0 + piece.turn_rad * i / n;
        p = centre - sign * radius * Eigen::Vector2d(-std::sin(h), std::cos(h));
        axis.push_back({p, Eigen::Vector2d(std::cos(h), std::sin(h))});
        s_of.push_back(s + piece.length * i / n);
      }
      heading = h0 + piece.turn_rad;
    }
    s += piece.length;
  }
  // Parts of the tunnel far apart along the axis must not come near each other.
  for (size_t i = 0; i < axis.size(); ++i) {
    for (size_t j = i + 1; j < axis.size(); ++j) {
      if (s_of[j] - s_of[i] < 2.0 * width) continue;
      if ((axis[i].p - axis[j].p).norm() < width + 1.0) {
        d->failure = "the tunnel axis comes back near itself";
        return false;
      }
    }
  }
  // Cross-section: floor from right to left, left wall, arch (or flat roof), right wall.
  const double hw = 0.5 * width;
  std::vector<Eigen::Vector2d> profile;
  const int floor_parts = std::max(2, static_cast<int>(std::ceil(width / 2.0)));
  for (int i = 0; i <= floor_parts; ++i) profile.emplace_back(-hw + width * i / floor_parts, 0.0);
  if (flat) {
    for (int i = 0; i <= floor_parts; ++i)
      profile.emplace_back(hw - width * i / floor_parts, wall_h);
  } else {
    const int arch = 16;
    for (int k = 0; k <= arch; ++k) {
      const double a = kPi * k / arch;
      profile.emplace_back(hw * std::cos(a), wall_h + rise * std::sin(a));
    }
  }
  const Eigen::Vector2d inner(0.0, 0.5 * (wall_h + rise));
  const auto rings = d->mesh.AddSweptProfile(axis, profile, inner);
  d->mesh.AddCap(rings.front(), ProfilePointAt(axis.front(), inner),
                 Eigen::Vector3d(axis.front().t.x(), axis.front().t.y(), 0.0));
  d->mesh.AddCap(rings.back(), ProfilePointAt(axis.back(), inner),
                 Eigen::Vector3d(-axis.back().t.x(), -axis.back().t.y(), 0.0));

  FloorPlan& plan = d->plan;
  for (const AxisSample& a : axis) plan.tunnel_axis_W.push_back(a.p);
  plan.tunnel_half_width_m = hw;
  Eigen::Vector2d lo = axis[0].p, hi = axis[0].p;
  for (const AxisSample& a : axis) {
    lo = lo.cwiseMin(a.p);
    hi = hi.cwiseMax(a.p);
  }
  plan.min_W = lo - Eigen::Vector2d::Constant(hw + 0.2);
  plan.max_W = hi + Eigen::Vector2d::Constant(hw + 0.2);
  plan.regions.push_back({"the tunnel", plan.min_W, plan.max_W, o.min_passage_m});
  const AxisSample start = AxisAt(axis, s_of, 1.5);
  d->start_W = Eigen::Vector3d(Draw::Mm(start.p.x()), Draw::Mm(start.p.y()), 1.0);
  d->ceiling_m = Draw::Mm(wall_h + rise);

  d->Param("width_m", Fmt(width));
  d->Param("length_m", Fmt(length));
  d->Param("wall_height_m", Fmt(wall_h));
  d->Param("roof", flat ? "flat" : "arch rising " + Fmt(rise) + " m");
  d->Param("height_m", Fmt(wall_h + rise));
  d->Param("shape", shape);
  d->comments.push_back("vantage generated tunnel: " + Fmt(width, 2) + " m wide, " +
                        Fmt(wall_h + rise, 2) + " m high, axis " + Fmt(length, 1) + " m, " + shape);
  d->comments.push_back(std::string("vertical side walls ") + Fmt(wall_h, 2) + " m, " +
                        (flat ? "flat roof" : "elliptical arch rising " + Fmt(rise, 2) + " m") +
                        "; axis from (0,0) along +x");
  d->comments.push_back("inner surface, floor and both end caps; every normal into the tunnel");

  const int box_count = o.boxes ? *o.boxes : draw.Int(0, 8);
  std::vector<std::string> box_kinds;
  for (int n = 0; n < box_count; ++n) {
    bool placed = false;
    for (int attempt = 0; attempt < kItemTries && !placed; ++attempt) {
      const double height = draw.Real(0.4, 2.0);
      const double along = draw.Real(0.4, 2.0);
      const double max_depth = std::min(1.5, width - o.min_passage_m - 0.4);
      if (max_depth < 0.3) break;
      const double depth = draw.Real(0.3, max_depth);
      const AxisSample at = AxisAt(axis, s_of, draw.Real(3.5, length - 1.0));
      const Eigen::Vector2d left(-at.t.y(), at.t.x());
      const bool by_wall = draw.Chance(0.6);
      const double side = draw.Chance(0.5) ? 1.0 : -1.0;
      double offset;
      if (by_wall) {
        offset = side * (hw - draw.Real(0.05, 0.25) - 0.5 * depth);
      } else {
        const double room = width - depth - o.min_passage_m - 0.3;  // free lateral play
        offset = side * (hw - 0.15 - 0.5 * depth - draw.Real(0.0, std::max(0.0, room)));
      }
      Rect r;
      r.center_W = (at.p + offset * left).unaryExpr([](double v) { return Draw::Mm(v); });
      r.half_m = Eigen::Vector2d(Draw::Mm(0.5 * along), Draw::Mm(0.5 * depth));
      r.yaw_rad = std::atan2(at.t.y(), at.t.x()) + (by_wall ? 0.0 : draw.Real(-0.3, 0.3));
      r.yaw_rad = std::round(r.yaw_rad * 1e4) / 1e4;
      if (!BoxFits(r, *d, o)) continue;
      d->boxes.push_back(BoxOf(r, height));
      box_kinds.push_back(by_wall ? "by the tunnel wall" : "standing in the tunnel");
      placed = true;
    }
    if (!placed) {
      d->failure = "no place found for box " + std::to_string(n + 1);
      return false;
    }
  }
  for (size_t i = 0; i < box_kinds.size(); ++i)
    d->Param("box_" + std::to_string(i + 1), box_kinds[i]);

  const int person_count = o.people ? *o.people : draw.Int(0, 10);
  const double lane = hw - 0.5;  // largest lateral offset of a walking person
  auto lane_path = [&](double s0, double s1, double off) {
    std::vector<Eigen::Vector2d> pts;
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(s1 - s0) / 1.5)));
    for (int i = 0; i <= n; ++i) {
      const AxisSample a = AxisAt(axis, s_of, s0 + (s1 - s0) * i / n);
      pts.push_back(a.p + off * Eigen::Vector2d(-a.t.y(), a.t.x()));
    }
    return pts;
  };
  for (int n = 0; n < person_count; ++n) {
    bool placed = false;
    for (int attempt = 0; attempt < kItemTries && !placed; ++attempt) {
      MovingBox m = Person(draw);
      const int kind = draw.Pick({0.45, 0.2, 0.15, 0.2});
      std::vector<Eigen::Vector2d> wps;
      std::vector<double> dwell;
      std::string what;
      if (kind == 0) {
        double s0 = draw.Real(0.6, length - 0.6), s1 = draw.Real(0.6, length - 0.6);
        if (std::abs(s1 - s0) < 4.0) continue;
        wps = lane_path(s0, s1, draw.Real(-lane, lane));
        dwell.assign(wps.size(), 0.0);
        if (draw.Chance(0.4)) dwell.front() = Dwell(draw, 2.0, 20.0);
        if (draw.Chance(0.4)) dwell.back() = Dwell(draw, 2.0, 20.0);
        what = "walks along the tunnel";
      } else if (kind == 1) {
        if (lane < 0.8) continue;
        double s0 = draw.Real(0.6, length - 0.6), s1 = draw.Real(0.6, length - 0.6);
        if (std::abs(s1 - s0) < 4.0) continue;
        const double off = draw.Real(0.4, lane);
        wps = lane_path(s0, s1, off);
        const std::vector<Eigen::Vector2d> back = lane_path(s1, s0, -off);
        wps.insert(wps.end(), back.begin(), back.end());
        m.loop = true;
        dwell.assign(wps.size(), 0.0);
        what = "walks a loop, out on one side and back on the other";
      } else if (kind == 2) {
        const double s0 = draw.Real(0.6, length - 0.6);
        const AxisSample a = AxisAt(axis, s_of, s0);
        const Eigen::Vector2d left(-a.t.y(), a.t.x());
        wps = {a.p + lane * left, a.p - lane * left};
        dwell = {draw.Chance(0.6) ? Dwell(draw, 3.0, 30.0) : 0.0,
                 draw.Chance(0.6) ? Dwell(draw, 3.0, 30.0) : 0.0};
        what = "crosses the tunnel from wall to wall";
      } else {
        const double s0 = draw.Real(0.6, length - 0.6);
        const double s1 = std::clamp(s0 + draw.Real(-4.0, 4.0), 0.6, length - 0.6);
        const double off = (draw.Chance(0.5) ? 1.0 : -1.0) * draw.Real(0.0, lane);
        wps = lane_path(s0, s1, off);
        if (wps.size() > 2) wps = {wps.front(), wps.back()};
        if ((wps.front() - wps.back()).norm() < 1.0) continue;
        dwell = {Dwell(draw, 20.0, 120.0), Dwell(draw, 20.0, 120.0)};
        what = "stands in the tunnel for a long while, then moves on";
      }
      for (const Eigen::Vector2d& q : wps) m.waypoints_W.push_back(Floor(q));
      m.dwell_s = dwell;
      if (!MovingBoxDwells(m)) m.dwell_s.clear();
      if (!PersonFits(m, *d, o)) continue;
      d->people.push_back(m);
      d->Param("person_" + std::to_string(n + 1), DescribePerson(what, m));
      placed = true;
    }
    if (!placed) {
      d->failure = "no path found for person " + std::to_string(n + 1);
      return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Hall

bool DrawHall(Draw& draw, const WorldGeneratorOptions& o, Draft* d) {
  const double lx = o.size_m ? Draw::Mm(*o.size_m) : draw.Real(15.0, 30.0);
  // At most kMaxHallArea: the width shrinks for long halls (not below 10 m).
  const double ly = Draw::Mm(std::max(
      10.0, std::min(draw.Real(10.0, std::min(20.0, std::max(10.5, lx))), kMaxHallArea / lx)));
  const double t = draw.Real(0.2, 0.3);
  const double h = draw.Real(3.0, 5.0);
  FloorPlan& plan = d->plan;
  plan.min_W = Eigen::Vector2d(0.0, 0.0);
  plan.max_W = Eigen::Vector2d(lx, ly);
  plan.walls.push_back(AlignedRect(0.0, 0.0, lx, t));
  plan.walls.push_back(AlignedRect(0.0, ly - t, lx, ly));
  plan.walls.push_back(AlignedRect(0.0, t, t, ly - t));
  plan.walls.push_back(AlignedRect(lx - t, t, lx, ly - t));
  // Columns on a grid, at least 2 m from the walls.
  const double sx = draw.Real(4.5, 7.5), sy = draw.Real(4.5, 7.5);
  const int nx = std::max(1, static_cast<int>(std::floor((lx - 2.0 * (t + 2.0)) / sx)) + 1);
  const int ny = std::max(1, static_cast<int>(std::floor((ly - 2.0 * (t + 2.0)) / sy)) + 1);
  const double x0 = Draw::Mm(0.5 * (lx - (nx - 1) * sx)), y0 = Draw::Mm(0.5 * (ly - (ny - 1) * sy));
  const bool round = draw.Chance(0.5);
  const double size = round ? draw.Real(0.15, 0.4) : draw.Real(0.3, 0.8);
  const int sides = 16;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector2d c(Draw::Mm(x0 + i * sx), Draw::Mm(y0 + j * sy));
      if (round) {
        plan.columns.push_back({c, size});
      } else {
        Rect r;
        r.center_W = c;
        r.half_m = Eigen::Vector2d::Constant(0.5 * size);
        plan.walls.push_back(r);
      }
    }
  }
  for (const Rect& w : plan.walls) {
    d->mesh.AddBox(Eigen::Vector3d(w.center_W.x(), w.center_W.y(), 0.5 * h),
                   Eigen::Vector3d(2.0 * w.half_m.x(), 2.0 * w.half_m.y(), h));
  }
  for (const Circle& c : plan.columns) d->mesh.AddCylinder(c.center_W, c.radius_m, 0.0, h, sides);
  plan.regions.push_back(
      {"the hall", Eigen::Vector2d(t, t), Eigen::Vector2d(lx - t, ly - t), o.min_passage_m});
  // Start near the middle of the west wall, between column rows.
  double start_y = 0.5 * ly;
  if (ny >= 2) start_y = y0 + sy * (std::floor((ny - 1) / 2.0) + 0.5);
  d->start_W = Eigen::Vector3d(Draw::Mm(t + 1.0), Draw::Mm(start_y), 1.0);
  d->ceiling_m = h;
  d->Param("size_x_m", Fmt(lx));
  d->Param("size_y_m", Fmt(ly));
  d->Param("wall_height_m", Fmt(h));
  d->Param("wall_thickness_m", Fmt(t));
  d->Param("columns", std::to_string(nx * ny) + " " + (round ? "round r " : "square ") + Fmt(size) +
                          " m, " + std::to_string(nx) + " x " + std::to_string(ny) + " spaced " +
                          Fmt(sx) + " x " + Fmt(sy) + " m");
  d->comments.push_back("vantage generated hall: " + Fmt(lx, 2) + " x " + Fmt(ly, 2) +
                        " m, walls " + Fmt(t, 2) + " m thick and " + Fmt(h, 2) + " m high");
  d->comments.push_back(std::to_string(nx * ny) +
                        (round ? " round columns r " : " square columns ") + Fmt(size, 2) +
                        " m on a " + Fmt(sx, 2) + " x " + Fmt(sy, 2) + " m grid");
  d->comments.push_back("closed solids with outward normals; no floor or ceiling");

  const Eigen::Vector2d in_lo(t, t), in_hi(lx - t, ly - t);
  auto hall_point = [&](double margin) {
    return Eigen::Vector2d(draw.Real(in_lo.x() + margin, in_hi.x() - margin),
                           draw.Real(in_lo.y() + margin, in_hi.y() - margin));
  };
  const int box_count = o.boxes ? *o.boxes : draw.Int(0, 8);
  std::vector<std::string> box_kinds;
  for (int n = 0; n < box_count; ++n) {
    bool placed = false;
    for (int attempt = 0; attempt < kItemTries && !placed; ++attempt) {
      const double height = draw.Real(0.4, 2.0);
      const double a = draw.Real(0.3, 2.0), b = draw.Real(0.3, 1.5);
      const int kind = draw.Pick({0.4, 0.3, 0.3});
      Rect r;
      r.half_m = Eigen::Vector2d(0.5 * a, 0.5 * b);
      std::string what;
      if (kind == 0) {
        const int side = draw.Int(0, 3);
        const double gap = draw.Real(0.02, 0.2);
        if (side < 2) {
          r.center_W =
              Eigen::Vector2d(draw.Real(in_lo.x() + 0.5 * a, in_hi.x() - 0.5 * a),
                              side == 0 ? in_lo.y() + gap + 0.5 * b : in_hi.y() - gap - 0.5 * b);
        } else {
          std::swap(r.half_m.x(), r.half_m.y());
          r.center_W =
              Eigen::Vector2d(side == 2 ? in_lo.x() + gap + 0.5 * b : in_hi.x() - gap - 0.5 * b,
                              draw.Real(in_lo.y() + 0.5 * a, in_hi.y() - 0.5 * a));
        }
        what = "by a wall";
      } else if (kind == 1) {
        const int i = draw.Int(0, nx - 1), j = draw.Int(0, ny - 1);
        const Eigen::Vector2d c(x0 + i * sx, y0 + j * sy);
        const double angle = draw.Real(0.0, 2.0 * kPi);
        const double column_half = round ? size : 0.5 * size;  // radius or half side
        const double reach = column_half + 0.05 + r.half_m.norm();
        r.center_W = c + reach * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        what = "by a column";
      } else {
        r.center_W = hall_point(1.0);
        r.yaw_rad = draw.Real(-kPi / 2, kPi / 2);
        what = "standing in the hall";
      }
      r.center_W = r.center_W.unaryExpr([](double v) { return Draw::Mm(v); });
      r.half_m = r.half_m.unaryExpr([](double v) { return Draw::Mm(v); });
      r.yaw_rad = std::round(r.yaw_rad * 1e4) / 1e4;
      if (!BoxFits(r, *d, o)) continue;
      d->boxes.push_back(BoxOf(r, height));
      box_kinds.push_back(what);
      placed = true;
    }
    if (!placed) {
      d->failure = "no place found for box " + std::to_string(n + 1);
      return false;
    }
  }
  for (size_t i = 0; i < box_kinds.size(); ++i)
    d->Param("box_" + std::to_string(i + 1), box_kinds[i]);

  const int person_count = o.people ? *o.people : draw.Int(0, 10);
  for (int n = 0; n < person_count; ++n) {
    bool placed = false;
    for (int attempt = 0; attempt < kItemTries && !placed; ++attempt) {
      MovingBox m = Person(draw);
      const int kind = draw.Pick({0.3, 0.25, 0.2, 0.25});
      std::vector<Eigen::Vector2d> wps;
      std::vector<double> dwell;
      std::string what;
      if (kind == 0) {
        wps = {hall_point(0.5), hall_point(0.5)};
        if ((wps[0] - wps[1]).norm() < 3.0) continue;
        dwell = {draw.Chance(0.4) ? Dwell(draw, 2.0, 20.0) : 0.0,
                 draw.Chance(0.4) ? Dwell(draw, 2.0, 20.0) : 0.0};
        what = "walks across the hall";
      } else if (kind == 1) {
        // A loop around a block of columns, midway between the rows.
        const int i0 = draw.Int(-1, nx - 1), j0 = draw.Int(-1, ny - 1);
        const int i1 = std::min(nx, i0 + draw.Int(1, 2)), j1 = std::min(ny, j0 + draw.Int(1, 2));
        auto mid = [&](int i, int j) {
          const double x = std::clamp(x0 + (i + 0.5) * sx, in_lo.x() + 0.5, in_hi.x() - 0.5);
          const double y = std::clamp(y0 + (j + 0.5) * sy, in_lo.y() + 0.5, in_hi.y() - 0.5);
          return Eigen::Vector2d(x, y);
        };
        wps.clear();
        wps.push_back(mid(i0, j0));
        wps.push_back(mid(i1, j0));
        wps.push_back(mid(i1, j1));
        wps.push_back(mid(i0, j1));
        if ((wps[0] - wps[2]).norm() < 2.0) continue;
        m.loop = true;
        dwell.assign(4, 0.0);
        what = "walks a loop around columns";
      } else if (kind == 2) {
        const int side = draw.Int(0, 3);
        const double off = draw.Real(0.6, 1.2);
        if (side < 2) {
          const double yy = side == 0 ? in_lo.y() + off : in_hi.y() - off;
          wps = {Eigen::Vector2d(draw.Real(in_lo.x() + 0.6, in_hi.x() - 0.6), yy),
                 Eigen::Vector2d(draw.Real(in_lo.x() + 0.6, in_hi.x() - 0.6), yy)};
        } else {
          const double xx = side == 2 ? in_lo.x() + off : in_hi.x() - off;
          wps = {Eigen::Vector2d(xx, draw.Real(in_lo.y() + 0.6, in_hi.y() - 0.6)),
                 Eigen::Vector2d(xx, draw.Real(in_lo.y() + 0.6, in_hi.y() - 0.6))};
        }
        if ((wps[0] - wps[1]).norm() < 3.0) continue;
        dwell = {draw.Chance(0.4) ? Dwell(draw, 2.0, 20.0) : 0.0,
                 draw.Chance(0.4) ? Dwell(draw, 2.0, 20.0) : 0.0};
        what = "walks along a wall";
      } else {
        const Eigen::Vector2d a = hall_point(0.5);
        const Eigen::Vector2d b = a + Eigen::Vector2d(draw.Real(-4.0, 4.0), draw.Real(-4.0, 4.0));
        if ((a - b).norm() < 1.0) continue;
        wps = {a, b};
        dwell = {Dwell(draw, 20.0, 120.0), Dwell(draw, 20.0, 120.0)};
        what = "stands in the hall for a long while, then moves on";
      }
      for (const Eigen::Vector2d& q : wps) m.waypoints_W.push_back(Floor(q));
      m.dwell_s = dwell;
      if (!MovingBoxDwells(m)) m.dwell_s.clear();
      if (!PersonFits(m, *d, o)) continue;
      d->people.push_back(m);
      d->Param("person_" + std::to_string(n + 1), DescribePerson(what, m));
      placed = true;
    }
    if (!placed) {
      d->failure = "no path found for person " + std::to_string(n + 1);
      return false;
    }
  }
  return true;
}

}  // namespace

const char* WorldKindName(WorldKind kind) {
  switch (kind) {
    case WorldKind::kOffice:
      return "office";
    case WorldKind::kTunnel:
      return "tunnel";
    case WorldKind::kHall:
      return "hall";
  }
  return "office";
}

std::optional<WorldKind> WorldKindFromName(const std::string& name) {
  for (WorldKind k : {WorldKind::kOffice, WorldKind::kTunnel, WorldKind::kHall}) {
    if (name == WorldKindName(k)) return k;
  }
  return std::nullopt;
}

Status WorldGeneratorOptions::Validate() const {
  if (boxes && (*boxes < 0 || *boxes > 8)) {
    return Status::InvalidArgument("boxes must be between 0 and 8, got " + std::to_string(*boxes));
  }
  if (people && (*people < 0 || *people > 10)) {
    return Status::InvalidArgument("people must be between 0 and 10, got " +
                                   std::to_string(*people));
  }
  if (size_m) {
    const double lo = kind == WorldKind::kOffice ? 15.0 : kind == WorldKind::kTunnel ? 15.0 : 12.0;
    const double hi = kind == WorldKind::kOffice ? 40.0 : kind == WorldKind::kTunnel ? 60.0 : 40.0;
    if (!(*size_m >= lo && *size_m <= hi)) {
      return Status::InvalidArgument("size_m of kind " + std::string(WorldKindName(kind)) +
                                     " must be between " + Fmt(lo, 0) + " and " + Fmt(hi, 0) +
                                     " m, got " + Fmt(*size_m, 3));
    }
  }
  if (!(reach_clearance_m >= drone_radius_m && reach_clearance_m <= 0.6)) {
    return Status::InvalidArgument("reach_clearance_m must be between drone_radius_m and 0.6 m");
  }
  if (max_attempts < 1 || max_attempts > 100000) {
    return Status::InvalidArgument("max_attempts must be between 1 and 100000");
  }
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(drone_radius_m) || drone_radius_m > 1.0) {
    return Status::InvalidArgument("drone_radius_m must be in (0, 1] m");
  }
  if (!(start_wall_margin_m >= 0.0 && start_wall_margin_m <= 2.0)) {
    return Status::InvalidArgument("start_wall_margin_m must be in [0, 2] m");
  }
  if (!(start_person_margin_m >= 0.0 && start_person_margin_m <= 3.0)) {
    return Status::InvalidArgument("start_person_margin_m must be in [0, 3] m");
  }
  if (!(min_passage_m >= 2.0 * drone_radius_m && min_passage_m <= 1.5)) {
    return Status::InvalidArgument(
        "min_passage_m must be between twice drone_radius_m and 1.5 m (narrowest corridor is 1.6 "
        "m)");
  }
  if (!positive(path_step_m) || path_step_m > 0.05) {
    return Status::InvalidArgument("path_step_m must be in (0, 0.05] m");
  }
  if (!positive(grid_cell_m) || grid_cell_m > 0.2) {
    return Status::InvalidArgument("grid_cell_m must be in (0, 0.2] m");
  }
  return Status::Ok();
}

WorldSanity CheckGeneratedWorld(const GeneratedWorld& world, const WorldGeneratorOptions& o) {
  WorldSanity sanity;
  const FloorPlan& plan = world.plan;
  const Scenario& s = world.scenario;
  std::vector<Rect> boxes;
  for (const OrientedBox& b : s.static_obstacles) boxes.push_back(RectOf(b));
  const ClearanceField field(plan, boxes, 2.0);
  const Eigen::Vector2d start = s.start_W.head<2>();
  auto fail = [&sanity](const std::string& what) {
    if (sanity.failure.empty()) sanity.failure = what;
  };
  sanity.start_wall_clearance_m = field.At(start);
  if (sanity.start_wall_clearance_m < o.drone_radius_m + o.start_wall_margin_m) {
    fail("the start is " + Fmt(sanity.start_wall_clearance_m, 3) + " m from a wall or box");
  }
  sanity.box_wall_clearance_m = kInf;
  for (size_t i = 0; i < boxes.size(); ++i) {
    sanity.box_wall_clearance_m =
        std::min(sanity.box_wall_clearance_m, BoxWallDistance(plan, boxes[i]));
  }
  if (sanity.box_wall_clearance_m < kBoxWallGap) fail("a box touches or cuts a wall");
  sanity.person_clearance_m = kInf;
  sanity.start_person_clearance_m = kInf;
  for (const MovingBox& m : s.dynamic_obstacles) {
    const PathCheck c = CheckPath(m, field, start, o.path_step_m);
    sanity.person_clearance_m = std::min(sanity.person_clearance_m, c.clearance_m);
    sanity.start_person_clearance_m = std::min(sanity.start_person_clearance_m, c.start_m);
  }
  if (sanity.person_clearance_m < kPersonMargin) fail("a person's path runs into a wall or box");
  if (sanity.start_person_clearance_m < o.drone_radius_m + o.start_person_margin_m) {
    fail("a person passes " + Fmt(sanity.start_person_clearance_m, 3) + " m from the start");
  }
  const Reachability r = CheckReachability(plan, boxes, start, o);
  sanity.regions = static_cast<int>(plan.regions.size());
  sanity.unreachable_regions = r.unreachable_regions;
  sanity.cut_off_area_m2 = r.cut_off_area_m2;
  if (!r.failure.empty()) fail(r.failure);
  return sanity;
}

Scenario StaticScenario(const Scenario& scenario) {
  Scenario s = scenario;
  s.name += "-static";
  s.static_obstacles.clear();
  s.dynamic_obstacles.clear();
  return s;
}

Status GenerateWorld(const WorldGeneratorOptions& options, GeneratedWorld* world) {
  if (Status st = options.Validate(); !st.ok()) return st;
  std::string last_failure;
  std::vector<std::string> refused;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    Draw draw(SubSeed(options.kind, options.seed, attempt));
    Draft d;
    bool ok = false;
    switch (options.kind) {
      case WorldKind::kOffice:
        ok = DrawOffice(draw, options, &d);
        break;
      case WorldKind::kTunnel:
        ok = DrawTunnel(draw, options, &d);
        break;
      case WorldKind::kHall:
        ok = DrawHall(draw, options, &d);
        break;
    }
    if (!ok) {
      last_failure = d.failure;
      refused.push_back(last_failure);
      continue;
    }
    GeneratedWorld w;
    w.kind = options.kind;
    w.seed = options.seed;
    w.attempts = attempt + 1;
    w.mesh = std::move(d.mesh);
    w.plan = std::move(d.plan);
    Scenario& s = w.scenario;
    s.name = std::string(WorldKindName(options.kind)) + "-" + std::to_string(options.seed);
    s.reference_map = "map.ply";
    s.start_W = d.start_W;
    s.static_obstacles = d.boxes;
    s.dynamic_obstacles = d.people;
    s.ceiling_mode = CeilingMode::kHeight;
    s.ceiling_z_m = d.ceiling_m;
    s.seed = options.seed;
    const WorldSanity sanity = CheckGeneratedWorld(w, options);
    if (!sanity.failure.empty()) {
      last_failure = sanity.failure;
      refused.push_back(last_failure);
      continue;
    }
    w.refused_draws = refused;
    w.min_W = w.mesh.vertices_W.front();
    w.max_W = w.mesh.vertices_W.front();
    for (const Eigen::Vector3d& v : w.mesh.vertices_W) {
      w.min_W = w.min_W.cwiseMin(v);
      w.max_W = w.max_W.cwiseMax(v);
    }
    w.parameters.push_back({"kind", WorldKindName(options.kind)});
    w.parameters.push_back({"seed", std::to_string(options.seed)});
    w.parameters.push_back({"attempts", std::to_string(w.attempts)});
    for (WorldParameter& p : d.parameters) w.parameters.push_back(std::move(p));
    w.parameters.push_back({"boxes", std::to_string(s.static_obstacles.size())});
    w.parameters.push_back({"people", std::to_string(s.dynamic_obstacles.size())});
    w.mesh_comments = std::move(d.comments);
    w.mesh_comments.push_back("case " + s.name + " (draw " + std::to_string(w.attempts) +
                              "); units metres, ENU, z up, floor z = 0; made by vantage "
                              "scenario generate");
    *world = std::move(w);
    return Status::Ok();
  }
  return Status::Infeasible("no sane " + std::string(WorldKindName(options.kind)) + " for seed " +
                            std::to_string(options.seed) + " in " +
                            std::to_string(options.max_attempts) +
                            " draws; the last failed: " + last_failure);
}

}  // namespace vantage
