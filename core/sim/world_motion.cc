// The simulated world, part: how the moving boxes (people) move along their waypoints.
#include "core/sim/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_set>

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include "core/sim/internal/world_parts.h"

namespace vantage {

using world_internal::LegCount;
using world_internal::LegLength;

namespace {

// Position along the path and the leg direction (unit, or zero) at arc length s from w0, where
// the path is traversed forward only (the ping-pong is folded in by the caller). length_of(i)
// gives the length of leg i of `legs`.
template <typename LengthOf>
void PointAlong(const MovingBox& box, int legs, const LengthOf& length_of, double s,
                Eigen::Vector3d* p, Eigen::Vector3d* dir) {
  const size_t n = box.waypoints_W.size();
  for (int i = 0; i < legs; ++i) {
    const size_t j = static_cast<size_t>(i);
    const Eigen::Vector3d& a = box.waypoints_W[j];
    const Eigen::Vector3d& b = box.waypoints_W[(j + 1) % n];
    const double length = length_of(i);
    if (s <= length || i + 1 == legs) {
      if (length <= 0.0) {
        *p = a;
        *dir = Eigen::Vector3d::Zero();
      } else {
        const double f = std::clamp(s / length, 0.0, 1.0);
        *p = a + f * (b - a);
        *dir = (b - a) / length;
      }
      return;
    }
    s -= length;
  }
  *p = box.waypoints_W.empty() ? Eigen::Vector3d::Zero() : box.waypoints_W[0];
  *dir = Eigen::Vector3d::Zero();
}

// MovingState for a box with stops (MovingBoxDwells): walks the visits of one period, standing
// dwell_s[k] at each. Ping-pong visits w0, w1, ..., wn, w(n-1), ..., w1; a loop visits w0 ... wn.
// Requires total > 0 and speed > 0. Allocates nothing.
template <typename LengthOf>
void DwellState(const MovingBox& box, const LengthOf& length_of, double t_s, Eigen::Vector3d* p,
                Eigen::Vector3d* v) {
  const int n = static_cast<int>(box.waypoints_W.size());
  const int visits = box.loop ? n : 2 * (n - 1);
  *p = box.waypoints_W[0];
  *v = Eigen::Vector3d::Zero();
  // Visit j: its waypoint, the next waypoint and the leg between them.
  auto visit = [&](int j, int* at, int* to, double* length) {
    if (box.loop) {
      *at = j;
      *to = (j + 1) % n;
      *length = length_of(j);
    } else if (j < n - 1) {
      *at = j;
      *to = j + 1;
      *length = length_of(j);
    } else {
      *at = 2 * (n - 1) - j;
      *to = *at - 1;
      *length = length_of(*to);
    }
  };
  double period = 0.0;
  for (int j = 0; j < visits; ++j) {
    int at, to;
    double length;
    visit(j, &at, &to, &length);
    period += box.dwell_s[static_cast<size_t>(at)] + length / box.speed_mps;
  }
  double phase = t_s > 0.0 ? std::fmod(t_s, period) : 0.0;
  for (int j = 0; j < visits; ++j) {
    int at, to;
    double length;
    visit(j, &at, &to, &length);
    const Eigen::Vector3d& a = box.waypoints_W[static_cast<size_t>(at)];
    const Eigen::Vector3d& b = box.waypoints_W[static_cast<size_t>(to)];
    const double dwell = box.dwell_s[static_cast<size_t>(at)];
    if (phase < dwell || (t_s <= 0.0 && dwell > 0.0)) {
      *p = a;
      *v = Eigen::Vector3d::Zero();
      return;
    }
    phase -= dwell;
    const double walk_s = length / box.speed_mps;
    if (phase < walk_s || j + 1 == visits) {
      if (length <= 0.0) {
        *p = a;
        *v = Eigen::Vector3d::Zero();
      } else {
        const double f = std::clamp(phase / walk_s, 0.0, 1.0);
        *p = a + f * (b - a);
        *v = (b - a) / length * box.speed_mps;
      }
      return;
    }
    phase -= walk_s;
  }
}

// Base centre and velocity of `box` at t_s; `total` is the sum of the leg lengths in leg order.
// Allocates nothing.
template <typename LengthOf>
void MovingState(const MovingBox& box, int legs, const LengthOf& length_of, double total,
                 double t_s, Eigen::Vector3d* p, Eigen::Vector3d* v) {
  *v = Eigen::Vector3d::Zero();
  if (box.waypoints_W.empty()) {
    *p = Eigen::Vector3d::Zero();
    return;
  }
  if (total > 0.0 && box.speed_mps > 0.0 && MovingBoxDwells(box)) {
    DwellState(box, length_of, t_s, p, v);
    return;
  }
  if (total <= 0.0 || box.speed_mps <= 0.0 || t_s <= 0.0) {
    *p = box.waypoints_W[0];
    if (total > 0.0 && box.speed_mps > 0.0) {
      Eigen::Vector3d dir;
      PointAlong(box, legs, length_of, 0.0, p, &dir);
      *v = dir * box.speed_mps;
    }
    return;
  }
  const double s = box.speed_mps * t_s;
  Eigen::Vector3d dir;
  if (box.loop) {
    PointAlong(box, legs, length_of, std::fmod(s, total), p, &dir);
    *v = dir * box.speed_mps;
    return;
  }
  // Ping-pong: a period of 2 * total, forward then backward.
  const double phase = std::fmod(s, 2.0 * total);
  if (phase <= total) {
    PointAlong(box, legs, length_of, phase, p, &dir);
    *v = dir * box.speed_mps;
  } else {
    PointAlong(box, legs, length_of, 2.0 * total - phase, p, &dir);
    *v = -dir * box.speed_mps;
  }
}

// MovingState computing the leg lengths on the fly.
void MovingState(const MovingBox& box, double t_s, Eigen::Vector3d* p, Eigen::Vector3d* v) {
  const int legs = LegCount(box);
  auto length_of = [&box](int i) { return LegLength(box, i); };
  double total = 0.0;
  for (int i = 0; i < legs; ++i) total += length_of(i);
  MovingState(box, legs, length_of, total, t_s, p, v);
}

}  // namespace

bool MovingBoxDwells(const MovingBox& box) {
  for (double d : box.dwell_s) {
    if (d > 0.0) return true;
  }
  return false;
}

World::BoxFrame World::MovingFrameAt(int i, double t_s) const {
  const MovingBox& m = moving_boxes_[i];
  const std::vector<double>& lengths = moving_leg_lengths_m_[i];
  Eigen::Vector3d p, v;
  MovingState(
      m, static_cast<int>(lengths.size()), [&lengths](int k) { return lengths[k]; },
      moving_path_length_m_[i], t_s, &p, &v);
  // As MovingBoxCenterAt; the moving boxes stay axis-aligned (yaw 0: cos 1, sin 0 exactly).
  BoxFrame f;
  f.center_W = p + Eigen::Vector3d(0.0, 0.0, 0.5 * m.size_m.z());
  f.half_m = 0.5 * m.size_m;
  f.cos_yaw = 1.0;
  f.sin_yaw = 0.0;
  return f;
}

Eigen::Vector3d MovingBoxBaseAt(const MovingBox& box, double t_s) {
  Eigen::Vector3d p, v;
  MovingState(box, t_s, &p, &v);
  return p;
}

Eigen::Vector3d MovingBoxVelocityAt(const MovingBox& box, double t_s) {
  Eigen::Vector3d p, v;
  MovingState(box, t_s, &p, &v);
  return v;
}

Eigen::Vector3d MovingBoxCenterAt(const MovingBox& box, double t_s) {
  return MovingBoxBaseAt(box, t_s) + Eigen::Vector3d(0.0, 0.0, 0.5 * box.size_m.z());
}

}  // namespace vantage
