// The world generator, part: offices (rooms off corridors, doors, the people and boxes in them).
#include "core/sim/internal/world_generator_parts.h"

namespace vantage {
namespace worldgen_internal {

namespace {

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

}  // namespace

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
      placed = AddBox(r, height, what, o, d, &box_kinds);
    }
    if (!placed) {
      d->failure = "no place found for box " + std::to_string(n + 1);
      return false;
    }
  }
  ParamBoxKinds(box_kinds, d);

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
