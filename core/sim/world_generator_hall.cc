// The world generator, part: halls with columns (and their people and boxes).
#include "core/sim/internal/world_generator_parts.h"

namespace vantage {
namespace worldgen_internal {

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
      placed = AddBox(r, height, what, o, d, &box_kinds);
    }
    if (!placed) {
      d->failure = "no place found for box " + std::to_string(n + 1);
      return false;
    }
  }
  ParamBoxKinds(box_kinds, d);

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
