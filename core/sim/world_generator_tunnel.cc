// The world generator, part: tunnels (straight and curved, with their people and boxes).
#include "core/sim/internal/world_generator_parts.h"

namespace vantage {
namespace worldgen_internal {

namespace {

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

}  // namespace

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
      placed = AddBox(r, height, by_wall ? "by the tunnel wall" : "standing in the tunnel", o, d,
                      &box_kinds);
    }
    if (!placed) {
      d->failure = "no place found for box " + std::to_string(n + 1);
      return false;
    }
  }
  ParamBoxKinds(box_kinds, d);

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
      placed = AddPerson(m, wps, dwell, what, n, o, d);
    }
    if (!placed) {
      d->failure = "no path found for person " + std::to_string(n + 1);
      return false;
    }
  }
  return true;
}

}  // namespace worldgen_internal
}  // namespace vantage
