// The mission executor, part: sensor intake (the state estimate and its jumps, the people's
// tracks, the LiDAR scans and their check against the map, dropouts).
#include "core/flight/mission_executor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/common/angles.h"
#include "core/flight/internal/executor_parts.h"

namespace vantage {

using executor_internal::FiniteTrack;
using executor_internal::Fmt;
using executor_internal::NowMs;

bool MissionExecutor::IntakeState(double t_s, const ExecutorInputs& inputs) {
  const VehicleState* in = inputs.state;
  const bool state_ok = in != nullptr && in->valid && in->p_W.allFinite() && in->v_W.allFinite() &&
                        std::isfinite(in->yaw_rad);
  if (state_ok && started_ && last_state_time_s_ >= 0.0 &&
      t_s - last_state_time_s_ <= options_.state_timeout_s) {
    // A jump of the estimate: farther from the last one than the mean velocity explains.
    const Eigen::Vector3d expected_W =
        last_state_.p_W + 0.5 * (last_state_.v_W + in->v_W) * (t_s - last_state_time_s_);
    const double jump_m = (in->p_W - expected_W).norm();
    if (jump_m > options_.state_jump_m) {
      ++summary_.state_jumps;
      Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
            Fmt("state estimate jumped by %.2f m: braking, then re-planning from the new estimate",
                jump_m));
      jump_settle_until_s_ = t_s + options_.state_jump_settle_s;
      replan_after_jump_ = true;
      // The map and the estimate now disagree by the jump: what the scans look like against
      // the map from here is the new normal, not a wrong scan pose.
      scan_explained_history_.clear();
      scan_sector_history_.clear();
      mpc_->Reset();
    }
  }
  if (state_ok) {
    last_state_ = *in;
    last_state_time_s_ = t_s;
    if (state_dropout_) {
      state_dropout_ = false;
      Event(t_s, FlightEventType::kSensorRecovered, goal_.viewpoint, "state");
    }
  }
  return state_ok;
}

void MissionExecutor::AccountState(double t_s, bool state_ok, const VehicleState& state) {
  if (!state_ok && t_s - last_state_time_s_ > options_.state_timeout_s && !state_dropout_) {
    state_dropout_ = true;
    ++summary_.sensor_dropouts;
    Event(t_s, FlightEventType::kSensorDropout, goal_.viewpoint, "state");
  }

  if (state_ok) {
    summary_.min_clearance_m =
        std::min(summary_.min_clearance_m, map_->Distance(state.p_W, nullptr));
    if (have_prev_position_) summary_.path_length_m += (state.p_W - prev_position_W_).norm();
    prev_position_W_ = state.p_W;
    have_prev_position_ = true;
  }
}

void MissionExecutor::IntakeTracks(double t_s, const ExecutorInputs& inputs,
                                   const VehicleState& state) {
  // Obstacle tracks: the report, plus the people perception stopped reporting, coasting until
  // their place is seen empty (core/flight/track_memory.h).
  if (inputs.obstacles != nullptr) {
    std::vector<DynamicObstacleTrack> reported;
    for (const DynamicObstacleTrack& t : inputs.obstacles->tracks) {
      if (FiniteTrack(t)) reported.push_back(t);
    }
    const double new_time_s = std::isfinite(inputs.obstacles->t_s) ? inputs.obstacles->t_s : t_s;
    const int seen_before = tracks_.seen_empty_drops();
    const int aged_before = tracks_.age_drops();
    tracks_.Update(
        new_time_s, reported, state.p_W,
        [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
          return !map_->CastRay(a, b).hit;
        },
        map_.get());
    summary_.tracks_seen_empty += tracks_.seen_empty_drops() - seen_before;
    summary_.tracks_forgotten += tracks_.age_drops() - aged_before;
    tracks_time_s_ = new_time_s;
    have_tracks_ = true;
    if (!reported.empty()) people_seen_ = true;
  }
  // No report at all for longer than a coast: perception itself is gone.
  if (have_tracks_ && t_s - tracks_time_s_ > options_.tracks.max_coast_s) tracks_.Clear();
}

void MissionExecutor::IntakeScan(double t_s, const ExecutorInputs& inputs) {
  // LiDAR scans. A scan of which most returns are unusable (non-finite, or inside the
  // sensor's blind zone: a LiDAR reporting NaN or zero ranges) is refused whole, as if it had
  // not come; a run of them is a LiDAR dropout below.
  bool scan_usable = inputs.cloud != nullptr && inputs.cloud->T_WS.matrix().allFinite();
  const bool scan_checked = scan_usable && !inputs.cloud->points_S.empty();
  if (scan_checked) {
    const double min_sq = map_->options().min_range_m * map_->options().min_range_m;
    size_t unusable = 0;
    for (const Eigen::Vector3d& q : inputs.cloud->points_S) {
      if (!q.allFinite() || q.squaredNorm() < min_sq) ++unusable;
    }
    const size_t total = inputs.cloud->points_S.size();
    scan_usable = 2 * unusable <= total;
    if (!scan_usable) {
      ++summary_.scans_rejected;
      if (!scan_rejected_) {
        Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
              Fmt("lidar scan refused: %.0f of ", static_cast<double>(unusable)) +
                  std::to_string(total) + " returns non-finite or in the blind zone");
      }
    }
  }
  std::vector<DynamicObstacleTrack> scan_tracks;
  if (scan_usable) scan_tracks = TracksAt(t_s);
  if (scan_usable && options_.scan_consistency_ratio > 0.0 && !inputs.cloud->points_S.empty()) {
    scan_usable = ScanMatchesMap(t_s, *inputs.cloud, scan_tracks);
  }
  if (scan_checked) scan_rejected_ = !scan_usable;
  if (scan_usable) {
    const double t0 = NowMs();
    map_->InsertScan(inputs.cloud->points_S, inputs.cloud->T_WS, scan_tracks);
    const double ms = NowMs() - t0;
    map_insert_ms_.push_back(ms);
    if (log_ != nullptr) log_->WriteTiming(t_s, "map_insert", ms);
    ++summary_.scans_inserted;
    last_scan_time_s_ = t_s;
    if (scan_dropout_) {
      scan_dropout_ = false;
      Event(t_s, FlightEventType::kSensorRecovered, goal_.viewpoint, "lidar");
    }
  } else if (last_scan_time_s_ >= 0.0 && !scan_dropout_ &&
             t_s - last_scan_time_s_ > options_.scan_timeout_s) {
    scan_dropout_ = true;
    ++summary_.sensor_dropouts;
    Event(t_s, FlightEventType::kSensorDropout, goal_.viewpoint, "lidar");
  }
}

bool MissionExecutor::ScanMatchesMap(double t_s, const PointCloudInput& cloud,
                                     const std::vector<DynamicObstacleTrack>& scan_tracks) {
  bool usable = true;
  // Scan-to-map consistency: how many returns land where the map (or a track) has
  // something. Every k-th return, at most about 400, within the sensor's range.
  const std::vector<Eigen::Vector3d>& points = cloud.points_S;
  const size_t step = std::max<size_t>(1, points.size() / 400);
  const double max_sq = map_->options().max_range_m * map_->options().max_range_m;
  const double min_sq = map_->options().min_range_m * map_->options().min_range_m;
  // Per azimuth sector of the sensor: a new obstacle blocks a few sectors, a wrong pose
  // moves the returns of all of them.
  constexpr int kSectors = 12;
  std::array<int, kSectors> sector_considered{};
  std::array<int, kSectors> sector_explained{};
  size_t considered = 0;
  size_t explained = 0;
  for (size_t i = 0; i < points.size(); i += step) {
    const Eigen::Vector3d& q = points[i];
    if (!q.allFinite() || q.squaredNorm() < min_sq || q.squaredNorm() > max_sq) continue;
    const Eigen::Vector3d p_W = cloud.T_WS * q;
    // Floor and ceiling returns stay on their planes when the pose is off sideways or in
    // yaw, so they prove nothing: only returns between the geofence's floor and top, 0.25 m
    // inside, count.
    if (p_W.z() < mission_.bounds_min_W.z() + 0.25 || p_W.z() > mission_.bounds_max_W.z() - 0.25) {
      continue;
    }
    ++considered;
    bool near = map_->Distance(p_W, nullptr) <= options_.scan_explained_m;
    for (size_t k = 0; !near && k < scan_tracks.size(); ++k) {
      const DynamicObstacleTrack& tr = scan_tracks[k];
      near =
          ((p_W - tr.center_W).cwiseAbs() - tr.half_size_m).maxCoeff() <= options_.scan_explained_m;
    }
    const double azimuth = std::atan2(q.y(), q.x()) + kPi;  // [0, 2 pi]
    const int sector = std::min(kSectors - 1, static_cast<int>(azimuth / (2.0 * kPi) * kSectors));
    ++sector_considered[sector];
    if (near) {
      ++explained;
      ++sector_explained[sector];
    }
  }
  int sectors_seen = 0;
  int sectors_ok = 0;
  for (int k = 0; k < kSectors; ++k) {
    if (sector_considered[k] < 5) continue;
    ++sectors_seen;
    if (2 * sector_explained[k] >= sector_considered[k]) ++sectors_ok;
  }
  if (sectors_seen >= 4 && considered >= 30) {
    // Two scores: the fraction of returns explained, and the fraction of sectors whose
    // returns are mostly explained. A new obstacle lowers the first but few sectors; a wrong
    // pose lowers both. The scan is refused when both fall below scan_consistency_ratio
    // times their medians over the last accepted scans.
    const double point_score = static_cast<double>(explained) / static_cast<double>(considered);
    const double sector_score = static_cast<double>(sectors_ok) / static_cast<double>(sectors_seen);
    bool consistent = true;
    double point_median = 0.0;
    double sector_median = 0.0;
    const auto median_of = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    if (scan_explained_history_.size() >= 5) {
      point_median = median_of(scan_explained_history_);
      sector_median = median_of(scan_sector_history_);
      consistent = point_score >= options_.scan_consistency_ratio * point_median ||
                   sector_score >= options_.scan_consistency_ratio * sector_median;
    }
    if (!consistent && scan_inconsistent_ &&
        t_s - scan_inconsistent_since_s_ >= options_.scan_max_refusal_s) {
      // Never blind for long: a disagreement that lasts is the world or the estimate, not
      // one bad scan. Take the scans again, from a new baseline.
      Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
            Fmt("lidar scans have disagreed with the map for %.1f s: taking them again "
                "(the estimate or the map may be off)",
                t_s - scan_inconsistent_since_s_));
      scan_explained_history_.clear();
      scan_sector_history_.clear();
      consistent = true;
      scan_inconsistent_ = false;
    }
    if (!consistent && !scan_inconsistent_) scan_inconsistent_since_s_ = t_s;
    if (consistent && scan_inconsistent_) {
      Event(t_s, FlightEventType::kSensorRecovered, goal_.viewpoint,
            Fmt("lidar scans consistent with the map again (%.0f%% of returns, ",
                100.0 * point_score) +
                Fmt("%.0f%% of directions)", 100.0 * sector_score));
    }
    scan_inconsistent_ = !consistent;
    if (consistent) {
      scan_explained_history_.push_back(point_score);
      scan_sector_history_.push_back(sector_score);
      if (scan_explained_history_.size() > 20) {
        scan_explained_history_.erase(scan_explained_history_.begin());
        scan_sector_history_.erase(scan_sector_history_.begin());
      }
    } else {
      usable = false;
      ++summary_.scans_rejected;
      ++summary_.scans_inconsistent;
      if (!scan_rejected_) {  // Once per run of refused scans.
        Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
              Fmt("lidar scan refused: %.0f%% of its returns ", 100.0 * point_score) +
                  Fmt("and %.0f%% of its directions match the map ", 100.0 * sector_score) +
                  Fmt("(typically %.0f%% ", 100.0 * point_median) +
                  Fmt("and %.0f%%): its pose looks wrong", 100.0 * sector_median));
      }
    }
  }
  return usable;
}

}  // namespace vantage
