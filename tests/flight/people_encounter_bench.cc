// Encounters with people in a corridor, many of them: a bench for the people guard and giving
// way, where whole-mission flights are too few and too chaotic to tell two variants apart
// (every change of one encounter shifts all later ones). Each encounter is one short flight of
// the executor in the scripted corridor world (tests/support/executor_test_world.h): a
// corridor 1.6-3.0 m wide, two viewpoints along it, and one or two people walking its length
// at 0.3-1.5 m/s, head-on, from behind, or both at once, with the simulator's track noise. The
// draw depends only on the encounter's number, so two variants fly the same encounters and
// compare in pairs.
//
//   people_encounter_bench [--encounters N] [--first K] [--no-noise] [--list] [--logs DIR]
//                          [--let-pass]
//
// prints the contacts (vehicle centre nearer than its radius to a person's box), the closest
// approach and the viewpoints captured, per kind of encounter, by the room there is to let the
// walkers by, and in all. --list prints one line per encounter (with each walker's start and
// velocity); --logs writes each encounter's flight log to DIR/encounter-N.jsonl.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/common/angles.h"
#include "core/flight/mission_executor.h"
#include "tests/support/executor_test_world.h"

namespace vantage {
namespace executor_test {
namespace {

enum Kind { kHeadOn = 0, kFromBehind = 1, kBothWays = 2, kKinds = 3 };
const char* const kKindNames[kKinds] = {"head-on", "from behind", "both ways"};

struct Encounter {
  Kind kind = kHeadOn;
  double half_width_m = 1.5;
  // How much room the drone has to let the walkers by: the narrowest, over the walkers, of the
  // wider gap between a walker's footprint and a wall. Below the drone's diameter an encounter
  // ends in a contact unless the drone outruns the walker to the corridor's end (there is no
  // door or alcove to wait in); below the diameter plus the guard's clearance it can let them
  // by only nearer than that clearance.
  double room_m = std::numeric_limits<double>::infinity();
  World world;
  Mission mission;
};

// A person walking the corridor's length from x0 at speed_mps (signed along x), from t0 on.
Person Walker(double x0, double y0, double speed_mps, double t0_s) {
  Person p;
  p.start_W = Eigen::Vector3d(x0, y0, 0.9);
  p.velocity_W = Eigen::Vector3d(speed_mps, 0.0, 0.0);
  p.t_begin_s = t0_s;
  p.t_end_s = t0_s + 15.0 / std::abs(speed_mps);
  return p;
}

Encounter Draw(int number, bool noise) {
  std::mt19937 rng(static_cast<uint32_t>(1000003u * static_cast<uint32_t>(number) + 17u));
  auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  Encounter e;
  e.kind = static_cast<Kind>(number % kKinds);
  e.half_width_m = uniform(0.8, 1.5);
  const double h = e.half_width_m;
  e.world.reference = CorridorWalls(h, 14.0);
  // People keep 0.3 m from the walls with their 0.5 m footprint.
  const double lane = std::max(0.0, h - 0.55);
  auto walker = [&](bool east) {
    const double speed = uniform(0.3, 1.5);
    const double y0 = uniform(-lane, lane);
    return east ? Walker(-1.0, y0, speed, uniform(2.0, 12.0))
                : Walker(14.0, y0, -speed, uniform(0.0, 10.0));
  };
  if (e.kind == kHeadOn || e.kind == kBothWays) e.world.people.push_back(walker(false));
  if (e.kind == kFromBehind || e.kind == kBothWays) e.world.people.push_back(walker(true));
  if (noise) {
    e.world.track_position_noise_m = 0.11;
    e.world.track_velocity_noise_mps = 0.23;
    e.world.track_noise_seed = static_cast<uint32_t>(number) + 1u;
  }
  // Two viewpoints along the corridor, looking at the north wall from 0.3-0.6 m off the centre.
  e.mission = CorridorMission({{uniform(3.0, 5.0), uniform(0.0, std::min(0.6, lane)), 1.2},
                               {uniform(8.0, 11.0), uniform(-std::min(0.6, lane), 0.0), 1.2}},
                              {kPi / 2, kPi / 2});
  e.mission.bounds_min_W.y() = -h;
  e.mission.bounds_max_W.y() = h;
  e.mission.bounds_max_W.x() = 14.0;
  e.mission.return_to_start = true;  // Back down the corridor: more time among the walkers.
  for (const Person& p : e.world.people) {
    e.room_m = std::min(e.room_m, h - p.half_size_m.y() + std::abs(p.start_W.y()));
  }
  return e;
}

int Main(int argc, char** argv) {
  int encounters = 60;
  int first = 0;
  bool noise = true;
  bool list = false;
  std::string logs;
  bool let_pass = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "people_encounter_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--encounters") {
      encounters = std::atoi(value());
    } else if (a == "--first") {
      first = std::atoi(value());
    } else if (a == "--no-noise") {
      noise = false;
    } else if (a == "--list") {
      list = true;
    } else if (a == "--logs") {
      logs = value();
    } else if (a == "--let-pass") {
      let_pass = true;
    } else {
      std::fprintf(stderr,
                   "usage: people_encounter_bench [--encounters N] [--first K] [--no-noise] "
                   "[--list] [--logs DIR] [--let-pass]\n");
      return 2;
    }
  }
  MissionExecutorOptions options = TestOptions();
  options.give_way.guard_let_pass = let_pass;
  int contacts[kKinds] = {0, 0, 0};
  int flown[kKinds] = {0, 0, 0};
  // By room: 0 no room (below the diameter), 1 tight (below the diameter plus the guard's
  // clearance), 2 roomy.
  const char* const kRoomNames[3] = {"no room", "tight", "roomy"};
  int by_room[3] = {0, 0, 0}, by_room_contacts[3] = {0, 0, 0};
  int captured = 0;
  double clearance_sum = 0.0;
  double worst = std::numeric_limits<double>::infinity();
  for (int n = first; n < first + encounters; ++n) {
    const Encounter e = Draw(n, noise);
    const RunResult r = Fly(e.world, e.mission, options, 60.0);
    if (!logs.empty()) {
      const std::string path = logs + "/encounter-" + std::to_string(n) + ".jsonl";
      std::FILE* f = std::fopen(path.c_str(), "w");
      if (f == nullptr) {
        std::fprintf(stderr, "people_encounter_bench: cannot write %s\n", path.c_str());
        return 2;
      }
      std::fputs(r.log.c_str(), f);
      std::fclose(f);
    }
    const double radius = e.mission.limits.drone_radius_m;
    const double clearance = r.min_person_distance_m - radius;
    const bool contact = clearance < 0.0;
    ++flown[e.kind];
    if (contact) ++contacts[e.kind];
    const double diameter = 2.0 * radius;
    const int room = e.room_m < diameter                                        ? 0
                     : e.room_m < diameter + options.give_way.guard_clearance_m ? 1
                                                                                : 2;
    ++by_room[room];
    if (contact) ++by_room_contacts[room];
    captured += r.summary.viewpoints_visited;
    clearance_sum += std::max(clearance, -radius);
    worst = std::min(worst, clearance);
    if (list) {
      std::printf("%5d %-11s width %.2f m %-10s clearance %+.3f m  captured %d%s\n", n,
                  kKindNames[e.kind], 2.0 * e.half_width_m, kRoomNames[room], clearance,
                  r.summary.viewpoints_visited, contact ? "  CONTACT" : "");
      for (const Person& p : e.world.people) {
        std::printf("      walker from (%.2f, %.2f) at %+.2f m/s from t = %.1f s\n", p.start_W.x(),
                    p.start_W.y(), p.velocity_W.x(), p.t_begin_s);
      }
    }
  }
  int all_contacts = 0;
  for (int k = 0; k < kKinds; ++k) {
    std::printf("%-11s %3d encounters, %3d with a contact\n", kKindNames[k], flown[k], contacts[k]);
    all_contacts += contacts[k];
  }
  for (int k = 0; k < 3; ++k) {
    std::printf("%-11s %3d encounters, %3d with a contact\n", kRoomNames[k], by_room[k],
                by_room_contacts[k]);
  }
  std::printf(
      "all         %3d encounters, %3d with a contact; mean clearance %.3f m, worst %.3f m; "
      "%d of %d viewpoints captured (track noise %s)\n",
      encounters, all_contacts, clearance_sum / std::max(1, encounters), worst, captured,
      2 * encounters, noise ? "on" : "off");
  return 0;
}

}  // namespace
}  // namespace executor_test
}  // namespace vantage

int main(int argc, char** argv) { return vantage::executor_test::Main(argc, argv); }
